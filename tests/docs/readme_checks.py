"""Parsers and checks of the README's documented interface, shared by the tests in this folder.

Each ``*_problems`` function takes a README text and returns a list of human-readable
problems (empty when the README agrees with the code), so that the tests can run it on
the real README and on a deliberately broken copy.
"""

from __future__ import annotations

import functools
import glob
import itertools
import os
import re
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def readme_path() -> Path:
    """The README under test: ``$DAMPER_README`` if set (to check a copy), else the repo's."""
    return Path(os.environ.get("DAMPER_README") or ROOT / "README.md")


# -------------------------------------------------------------------- markdown pieces
FENCE = re.compile(r"^```(?P<lang>[\w-]*)\n(?P<body>.*?)^```\s*$", re.S | re.M)
SPAN = re.compile(r"`([^`\n]+(?:\n[^`\n]+)*)`")


def fenced_blocks(text: str) -> list[tuple[str, str]]:
    """(language, body) of each fenced code block."""
    return [(m["lang"], m["body"]) for m in FENCE.finditer(text)]


def code_spans(text: str) -> list[str]:
    """Inline code spans outside fenced blocks, with line breaks turned into spaces."""
    return [" ".join(m.group(1).split()) for m in SPAN.finditer(FENCE.sub("", text))]


# --------------------------------------------------------------------------- info
INFO_BLOCK = re.compile(r"<!-- info-keys -->\n(?P<body>.*?)<!-- /info-keys -->", re.S)
ABSENT = {"—", "-", "–", ""}
INFO_ENVS = ("damper_env/SemiActiveDamper-v0", "damper_env/SemiActiveDamperCycle-v0")


def _cells(line: str) -> list[str]:
    return [c.strip() for c in line.strip().strip("|").split("|")]


def _key(cell: str) -> str:
    """``energy["input"]`` -> ``energy.input``; backticks stripped."""
    k = cell.strip().strip("`")
    return re.sub(r'\["([^"]+)"\]', r".\1", k)


def documented_info_keys(text: str) -> dict[str, set[str]]:
    """Keys the README's info table lists for each env id (a cell of "—" means absent)."""
    m = INFO_BLOCK.search(text)
    if not m:
        return {}
    lines = [ln for ln in m["body"].splitlines() if ln.strip().startswith("|")]
    header = _cells(lines[0])
    cols = {}
    for env_id in INFO_ENVS:
        short = env_id.split("/", 1)[1]
        hits = [i for i, h in enumerate(header) if re.search(rf"`{re.escape(short)}`", h)]
        if len(hits) == 1:
            cols[env_id] = hits[0]
    out = {env_id: set() for env_id in cols}
    for ln in lines[2:]:
        cells = _cells(ln)
        for env_id, i in cols.items():
            if i < len(cells) and cells[i] not in ABSENT:
                out[env_id].add(_key(cells[0]))
    return out


def flatten(info: dict, prefix: str = "") -> set[str]:
    keys = set()
    for k, v in info.items():
        if isinstance(v, dict):
            keys |= flatten(v, f"{prefix}{k}.")
        else:
            keys.add(prefix + k)
    return keys


@functools.cache
def actual_info_keys(env_id: str) -> frozenset[str]:
    """Every key (nested ones as ``energy.input``) of the reset's and a step's info, in the
    default, passive and dissipative configurations of ``env_id``."""
    import gymnasium as gym

    import damper_env  # noqa: F401

    keys = set()
    for kw in ({}, {"actuation": "passive"}, {"actuation": "dissipative"}):
        env = gym.make(env_id, excitation_frequency=23.5, **kw)
        _, info = env.reset(seed=0)
        keys |= flatten(info)
        keys |= flatten(env.step(env.action_space.sample())[4])
        env.close()
    return frozenset(keys)


def info_problems(text: str, actual: dict[str, set[str]] | None = None) -> list[str]:
    actual = {e: set(actual_info_keys(e)) for e in INFO_ENVS} if actual is None else actual
    documented = documented_info_keys(text)
    if not documented:
        return ["no <!-- info-keys --> ... <!-- /info-keys --> table in the README"]
    out = []
    for env_id in INFO_ENVS:
        if env_id not in documented:
            out.append(f"the info table has no column for `{env_id.split('/', 1)[1]}`")
            continue
        doc, act = documented[env_id], actual[env_id]
        out += [f"{env_id}: info key {k!r} is not in the README's info table" for k in sorted(act - doc)]
        out += [f"{env_id}: the README documents info key {k!r}, which the env no longer returns"
                for k in sorted(doc - act)]
    return out


# ----------------------------------------------------------------------- commands
#: the scripts whose README commands are checked: the name in a command -> how to run it
COMMAND = re.compile(r"python\s+(?P<script>-m\s+agents\.tuning|train\.py|evaluate\.py|benchmarks/\w+\.py)"
                     r"(?P<args>[^;|&)#\n]*)")
FLAG = re.compile(r"^--[A-Za-z][\w-]*")


def _expand_vars(block: str) -> str:
    """Join continued lines and substitute the block's own ``NAME="..."`` assignments."""
    block = block.replace("\\\n", " ")
    for name, value in re.findall(r'^\s*([A-Z_][A-Z0-9_]*)="([^"]*)"', block, re.M):
        block = block.replace(f"${name}", value).replace(f"${{{name}}}", value)
    return block


def readme_commands(text: str) -> list[tuple[str, list[str], str]]:
    """(script, flags, command text) of every README command of a checked script, from the
    bash blocks and the inline code spans."""
    sources = [_expand_vars(b) for lang, b in fenced_blocks(text) if lang in ("bash", "sh", "")]
    sources += code_spans(text)
    out = []
    for src in sources:
        for m in COMMAND.finditer(src):
            script = " ".join(m["script"].split())
            flags = []
            for tok in m["args"].split():
                f = FLAG.match(tok)
                if f:
                    flags.append(f.group(0))
            out.append((script, flags, " ".join(m.group(0).split())))
    return out


@functools.cache
def help_flags(script: str) -> frozenset[str]:
    """The flags in ``python SCRIPT --help`` (run from the repository root)."""
    argv = script.split() if script.startswith("-m") else [script]
    res = subprocess.run([sys.executable, *argv, "--help"], cwd=ROOT, capture_output=True, text=True, timeout=300)
    if res.returncode != 0:
        raise RuntimeError(f"python {script} --help failed ({res.returncode}): {res.stderr[-2000:]}")
    return frozenset(re.findall(r"(?<![\w-])--[A-Za-z][\w-]*", res.stdout))


def command_problems(text: str, helps=help_flags) -> list[str]:
    out = []
    cmds = readme_commands(text)
    if not cmds:
        return ["the README has no python train.py / evaluate.py / -m agents.tuning / benchmarks command"]
    for script, flags, cmd in cmds:
        if not script.startswith("-m") and not (ROOT / script).is_file():
            out.append(f"`{cmd}`: {script} does not exist")
            continue
        known = helps(script)
        out += [f"`{cmd}`: {f} is not in `python {script} --help`" for f in flags if f not in known]
    return out


# -------------------------------------------------------------------------- paths
#: folders that commands create at run time (not in a checkout), and other non-repo roots
RUNTIME = {"logs", "results", "logs_tip", "logs_dissipative", "results_dissipative", "logs_stress", ".venv",
           ".ci-venv", "tb", "site-packages"}
TOKEN = re.compile(r"(?<![\w/.$~{-])(?:\.?[A-Za-z_][\w.-]*|\{[\w,]+\})(?:/[\w.*{},-]*)+")
ENV_ID = re.compile(r"^damper_env/SemiActiveDamper\w*-v\d+$")
EXTENSIONS = (".py", ".json", ".yml", ".yaml", ".csv", ".png", ".md", ".zip", ".npz", ".toml", ".txt", ".pkl")


def _brace_expand(token: str) -> list[str] | None:
    """``a/{b,c}.yml`` -> [a/b.yml, a/c.yml]; None for a placeholder like ``{log-dir}/x``."""
    parts = re.split(r"(\{[^{}]*\})", token)
    options = []
    for p in parts:
        if p.startswith("{"):
            if "," not in p:
                return None
            options.append(p[1:-1].split(","))
        else:
            options.append([p])
    return ["".join(c) for c in itertools.product(*options)]


def top_level() -> set[str]:
    return {p.name for p in ROOT.iterdir()} - RUNTIME


def readme_paths(text: str) -> list[str]:
    """Repository paths the README names in code: tokens with a ``/`` whose first
    component is a top-level entry of the repository, or that end in a file extension;
    env ids, absolute paths, URLs and run-time output folders are left out."""
    # in a block without a language (the Layout tree) names are relative to the line's
    # folder, so there only paths from the repository root count
    sources = [(b, lang == "") for lang, b in fenced_blocks(text)] + [(s, False) for s in code_spans(text)]
    tops = top_level()
    found = []
    for src, tree in sources:
        for tok in TOKEN.findall(src):
            tok = tok.rstrip(".,:;")
            first = tok.split("/", 1)[0]
            if ENV_ID.match(tok) or first in RUNTIME or "://" in tok:
                continue
            if first in tops or (not tree and tok.endswith(EXTENSIONS) and "{" not in first):
                if tok not in found:
                    found.append(tok)
    return found


def path_problems(text: str, root: Path = ROOT) -> list[str]:
    out = []
    paths = readme_paths(text)
    if not paths:
        return ["the README names no repository path in code"]
    for tok in paths:
        expanded = _brace_expand(tok)
        if expanded is None:
            continue
        for p in expanded:
            if not glob.glob(str(root / p.rstrip("/"))):
                out.append(f"the README names `{tok}`, but {p} does not exist")
    return out
