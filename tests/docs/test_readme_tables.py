"""The README's result tables equal what agents.readme_tables writes from the result files."""

import re
import subprocess
import sys

import pytest
from readme_checks import ROOT, readme_path

from agents import readme_tables


@pytest.fixture(scope="module")
def readme():
    return readme_path().read_text()


@pytest.fixture(scope="module")
def generated():
    return readme_tables.generate()


def test_readme_tables_equal_the_generated_ones(readme, generated):
    problems = readme_tables.problems(readme, generated)
    assert not problems, "\n\n".join(problems) + "\n\nrun: python -m agents.readme_tables --write"


def test_every_generated_table_is_marked_once(readme, generated):
    assert set(readme_tables.readme_tables(readme)) == set(generated)


def _change_first_number(body: str) -> str:
    """The table body with the first decimal number of its first data row changed."""
    lines = body.splitlines(keepends=True)
    lines[2] = re.sub(r"\d\.\d", lambda m: m.group(0)[0] + "." + str((int(m.group(0)[2]) + 1) % 10), lines[2], count=1)
    return "".join(lines)


@pytest.mark.parametrize("name", sorted(readme_tables.TABLES))
def test_a_changed_number_is_caught(readme, generated, name):
    body = readme_tables.readme_tables(readme)[name]
    broken = readme.replace(body, _change_first_number(body), 1)
    assert broken != readme
    problems = readme_tables.problems(broken, generated)
    assert len(problems) == 1 and f"({name})" in problems[0], problems
    assert readme_tables.rewrite(broken, generated) == readme  # --write repairs it


def test_a_dropped_marker_is_caught(readme, generated):
    broken = readme.replace("<!-- table: baselines -->\n", "", 1)
    assert any("'baselines'" in p and "no <!-- table" in p for p in readme_tables.problems(broken, generated))


def test_check_cli_exits_1_with_a_diff_on_a_broken_copy(readme, tmp_path):
    body = readme_tables.readme_tables(readme)["agents"]
    copy = tmp_path / "README.md"
    copy.write_text(readme.replace(body, _change_first_number(body), 1))
    res = subprocess.run([sys.executable, "-m", "agents.readme_tables", "--check", "--readme", str(copy)], cwd=ROOT,
                         capture_output=True, text=True, timeout=120)
    assert res.returncode == 1, res.stdout + res.stderr
    assert "--- README.md (agents)" in res.stdout and "+++ generated from" in res.stdout
