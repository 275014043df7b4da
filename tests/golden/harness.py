"""Golden rollouts: seeded runs of every env mode, recorded before a refactor and replayed after.

This is a *regression* harness, not an oracle: it pins today's numbers so that a change that
is meant to move none of them (a split of modules, a rename) can prove it did not. Record
with ``python tests/golden/harness.py --record`` (only when a change is *meant* to move
numbers, and say so in the commit); ``tests/golden/test_golden.py`` replays. Both run the
rollouts in a fresh process with an empty numba cache (``fresh_env``).

Each rollout is a flat dict ``{key: array}``: observations, rewards, terminated/truncated
flags and every numeric leaf of ``info`` at every step (``info["energy"]["friction"]`` is
``info.energy.friction``). Per-cycle histories vary in length; they are concatenated and
their lengths stored.
"""

from __future__ import annotations

import argparse
import json
import platform
import subprocess
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np

import damper_env  # noqa: F401  (registers the envs)

HERE = Path(__file__).resolve().parent
ROLLOUTS = HERE / "rollouts.npz"
FINGERPRINT = HERE / "fingerprint.json"
EVAL_SUMMARY = HERE / "evaluate_quick_summary.json"
ENV_1MS = "damper_env/SemiActiveDamper-v0"
ENV_CYCLE = "damper_env/SemiActiveDamperCycle-v0"

#: keys whose values may move by rounding when the reward formulas are merged (issue 17)
REWARD_KEYS = ("reward", "info.reward_vibration", "info.reward_effort", "info.reward_stress")


#: info keys added after the recording (issue 18: ``info["context"]``, the nominal context with
#: contexts=None); they are new outputs, not changed ones, so the replay leaves them out
ADDED_INFO_KEYS = ("info.context",)


def _flatten(prefix: str, value, out: dict) -> None:
    head, _, rest = prefix.partition(".")  # "info" or "info0", "info1" ... (the SB3 adapter's)
    if head.startswith("info") and f"info.{rest}" in ADDED_INFO_KEYS:
        return
    if isinstance(value, dict):
        for k in sorted(value):
            _flatten(f"{prefix}.{k}", value[k], out)
    elif isinstance(value, (str, bytes)) or value is None:
        return
    else:
        arr = np.asarray(value)
        if arr.dtype == object:
            return
        out.setdefault(prefix, []).append(arr)


def _stack(steps: dict) -> dict:
    out = {}
    for k, seq in steps.items():
        shapes = {a.shape for a in seq}
        if len(shapes) == 1:
            out[k] = np.stack(seq)
        else:  # per-cycle histories: ragged along axis 0
            out[k] = np.concatenate(seq)
            out[k + ".__len"] = np.array([a.shape[0] for a in seq])
    return out


def _single(env_id: str, n_steps: int, seed: int, action_fn, reset_options=None, **kwargs) -> dict:
    env = gym.make(env_id, **kwargs)
    rng = np.random.default_rng(seed)
    steps: dict = {}
    obs, info = env.reset(seed=seed, options=reset_options)
    _flatten("obs", obs, steps)
    _flatten("reset_info", info, {})
    for t in range(n_steps):
        obs, reward, term, trunc, info = env.step(action_fn(rng, t, env))
        _flatten("obs", obs, steps)
        _flatten("reward", reward, steps)
        _flatten("terminated", term, steps)
        _flatten("truncated", trunc, steps)
        _flatten("info", info, steps)
        if term or trunc:
            obs, info = env.reset()
            _flatten("obs", obs, steps)
    env.close()
    return _stack(steps)


def _random(rng, t, env):
    return rng.uniform(-1.0, 1.0, env.action_space.shape).astype(np.float32)


def _smooth(rng, t, env):
    # a 23.5 Hz load modulation plus a little noise, like the trained agents' 1 ms actions
    a = 0.2 + 0.5 * np.sin(2 * np.pi * 23.5 * 1e-3 * t) + 0.05 * rng.standard_normal()
    return np.array([a], dtype=np.float32)


def _vector(n_steps: int, seed: int, **kwargs) -> dict:
    venv = gym.make_vec(ENV_1MS, num_envs=3, max_episode_steps=40, **kwargs)
    rng = np.random.default_rng(seed)
    steps: dict = {}
    obs, info = venv.reset(seed=seed)
    _flatten("obs", obs, steps)
    for _ in range(n_steps):
        obs, reward, term, trunc, info = venv.step(rng.uniform(-1, 1, venv.action_space.shape).astype(np.float32))
        for k, v in (("obs", obs), ("reward", reward), ("terminated", term), ("truncated", trunc), ("info", info)):
            _flatten(k, v, steps)
    venv.close()
    return _stack(steps)


def _sb3(n_steps: int, seed: int) -> dict:
    from damper_env.envs import SB3VecEnv

    venv = SB3VecEnv(num_envs=3, seed=seed, max_episode_steps=30)
    rng = np.random.default_rng(seed)
    steps: dict = {}
    obs = venv.reset()
    _flatten("obs", obs, steps)
    for _ in range(n_steps):
        obs, reward, done, infos = venv.step(rng.uniform(-1, 1, (3, 1)).astype(np.float32))
        _flatten("obs", obs, steps)
        _flatten("reward", reward, steps)
        _flatten("done", done, steps)
        for i, inf in enumerate(infos):
            _flatten(f"info{i}", {k: v for k, v in inf.items() if k != "TimeLimit.truncated"}, steps)
            _flatten(f"info{i}.truncated", bool(inf.get("TimeLimit.truncated", False)), steps)
    venv.close()
    return _stack(steps)


def rollouts() -> dict[str, dict]:
    """Every mode's golden rollout, as ``{mode: {key: array}}``."""
    opts = {"excitation_frequency": 23.5}
    return {
        "1ms_semi_active_random": _single(ENV_1MS, 300, 1, _random, max_episode_steps=250),
        "1ms_semi_active_smooth": _single(ENV_1MS, 200, 2, _smooth, opts),
        "1ms_semi_active_privileged_ff": _single(
            ENV_1MS, 150, 3, _random, opts, privileged=True,
            feedforward={"mean": 15000.0, "amplitude": 5000.0, "phase": 0.5}),
        "1ms_dissipative": _single(ENV_1MS, 120, 4, _random, opts, actuation="dissipative"),
        "1ms_passive": _single(ENV_1MS, 120, 5, _random, None, actuation="passive", damper_mass=0.3),
        "1ms_from_rest_effort": _single(ENV_1MS, 120, 6, _random, None, start="rest", effort_weight=0.1),
        "cycle_semi_active": _single(ENV_CYCLE, 14, 7, _random, None, max_episode_steps=10),
        "cycle_stress": _single(ENV_CYCLE, 8, 8, _random, opts, stress_weight=1.0),
        "cycle_dissipative": _single(ENV_CYCLE, 5, 9, _random, opts, actuation="dissipative"),
        "cycle_passive": _single(ENV_CYCLE, 5, 10, _random, None, actuation="passive", damper_mass=0.15),
        "1ms_brake": _single(ENV_1MS, 150, 14, _random, opts, actuation="brake"),  # issue 21
        "cycle_brake": _single(ENV_CYCLE, 6, 15, _random, opts, actuation="brake"),
        "vector": _vector(100, 11),
        "vector_dissipative": _vector(30, 12, actuation="dissipative"),
        "sb3_adapter": _sb3(80, 13),
    }


def fingerprint() -> dict:
    import numba
    import scipy

    cpu = ""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return {"machine": platform.machine(), "cpu": cpu, "python": platform.python_version(),
            "numpy": np.__version__, "scipy": scipy.__version__, "numba": numba.__version__}


def evaluate_quick(out: Path) -> dict:
    """``evaluate.py --quick`` on one committed model; returns its summary.json."""
    root = HERE.parent.parent
    subprocess.run([sys.executable, str(root / "evaluate.py"), "--quick", "--workers", "1", "--out", str(out),
                    "--models", str(root / "docs/results/models/sac_seed0"), "--no-plots"],
                   check=True, cwd=root, capture_output=True, env=fresh_env(out / "numba_cache"))
    return json.loads((out / "summary.json").read_text())


def fresh_env(cache_dir: Path) -> dict:
    """The environment of a process whose numba kernels are compiled afresh.

    The core's substep kernel is compiled with ``fastmath``; a kernel loaded from numba's
    on-disk cache and one compiled in the process differ in the last bits of the energy
    ledger (seen here: ``actuator_work`` by up to 7e-15 J). A clean clone, as in CI,
    always compiles afresh, so the golden files are recorded, and replayed, that way:
    with an empty ``NUMBA_CACHE_DIR``.
    """
    import os

    return {**os.environ, "NUMBA_CACHE_DIR": str(cache_dir)}


def write_rollouts(path: Path) -> int:
    data = {f"{mode}/{k}": v for mode, d in rollouts().items() for k, v in d.items()}
    np.savez_compressed(path, **data)
    return len(data)


def replay_fresh(out: Path) -> Path:
    """Run the rollouts in a fresh process with an empty numba cache; return the npz path."""
    out.mkdir(parents=True, exist_ok=True)
    path = out / "rollouts.npz"
    subprocess.run([sys.executable, __file__, "--write", str(path)], check=True, cwd=HERE.parent.parent,
                   env=fresh_env(out / "numba_cache"), capture_output=True)
    return path


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--record", action="store_true", help="overwrite the golden files")
    ap.add_argument("--write", metavar="NPZ", help="write the rollouts of this process to NPZ (no golden file)")
    args = ap.parse_args(argv)
    if args.write:
        write_rollouts(Path(args.write))
        return
    if not args.record:
        ap.error("pass --record to overwrite the golden files (pytest tests/golden replays them)")
    import shutil
    import tempfile

    with tempfile.TemporaryDirectory() as tmp:
        shutil.copyfile(replay_fresh(Path(tmp) / "rollouts"), ROLLOUTS)
        EVAL_SUMMARY.write_text(json.dumps(evaluate_quick(Path(tmp) / "eval"), indent=1) + "\n")
    FINGERPRINT.write_text(json.dumps(fingerprint(), indent=1) + "\n")
    print(f"wrote {ROLLOUTS.name}, {FINGERPRINT.name}, {EVAL_SUMMARY.name}")


if __name__ == "__main__":
    main()
