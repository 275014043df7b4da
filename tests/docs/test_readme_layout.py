"""The README's Layout section names every module of the packages, and no module that is gone;
its gravity figure is the scenario's g / (Omega^2 R)."""

import math
import re
from pathlib import Path

import pytest
from readme_checks import readme_path

ROOT = Path(__file__).resolve().parents[2]
PACKAGES = ("damper_env", "agents")


def layout_block(text: str) -> str:
    m = re.search(r"^## Layout\n.*?^```\n(?P<body>.*?)^```", text, re.S | re.M)
    assert m, "the README has no Layout section with a code block"
    return m.group("body")


def layout_problems(text: str) -> list[str]:
    block = layout_block(text)
    named = set(re.findall(r"([A-Za-z_][\w]*\.py)\b", block))
    modules = {p.name for pkg in PACKAGES for p in (ROOT / pkg).rglob("*.py") if p.name != "__init__.py"}
    problems = [f"{m} is in the tree but not in the Layout section" for m in sorted(modules - named)]
    top = {p.name for p in ROOT.glob("*.py")} | {p.name for p in (ROOT / "benchmarks").glob("*.py")}
    problems += [f"the Layout section names {m}, which is not in the tree"
                 for m in sorted(named - modules - top)]
    return problems


def test_layout_matches_the_tree():
    problems = layout_problems(readme_path().read_text())
    assert not problems, "\n".join(problems)


@pytest.mark.parametrize("edit, expected", [
    (lambda s: s.replace("stress.py (root bending stress), ", ""), "stress.py is in the tree but not"),
    (lambda s: s.replace("render.py\n", "render.py, viewer.py\n", 1), "names viewer.py, which is not"),
])
def test_a_stale_layout_is_caught(edit, expected):
    text = readme_path().read_text()
    broken = edit(text)
    assert broken != text
    assert any(expected in p for p in layout_problems(broken))


def test_gravity_ratio_is_the_scenarios():
    from damper_env.physics import default_scenario

    sc = default_scenario()
    ratio = round(sc.excitation.rotor_speed ** 2 * sc.damper.radius / 9.80665)
    text = readme_path().read_text()
    assert f"1/{ratio}" in text
    assert not re.search(rf"1/(?!{ratio}\b)\d{{4,}}\b of the centrifugal", text)
    assert math.isclose(ratio, 4026, rel_tol=1e-3)  # (2 pi 50)^2 * 0.4 / g
