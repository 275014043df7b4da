"""Every flag of a README command of train.py, evaluate.py, agents.tuning or a benchmark is
in that script's --help."""

import pytest
from readme_checks import command_problems, readme_commands, readme_path


@pytest.fixture(scope="module")
def readme():
    return readme_path().read_text()


def test_readme_command_flags_are_in_help(readme):
    problems = command_problems(readme)
    assert not problems, "\n".join(problems)


def test_every_checked_script_appears(readme):
    scripts = {s for s, _, _ in readme_commands(readme)}
    assert {"train.py", "evaluate.py", "-m agents.tuning", "benchmarks/variants.py"} <= scripts


@pytest.mark.parametrize("snippet, expected", [
    ("Run `python train.py --algo sac --no-such-flag`.", "--no-such-flag is not in `python train.py --help`"),
    ("```bash\npython evaluate.py --quick \\\n    --fast --out /tmp/x\n```\n",
     "--fast is not in `python evaluate.py --help`"),
    ("```bash\nARGS=\"--total-steps 9\"\npython train.py $ARGS\n```\n", "--total-steps is not in"),
    ("`python -m agents.tuning --grid coarse`", "--grid is not in `python -m agents.tuning --help`"),
    ("`python benchmarks/no_such_bench.py`", "benchmarks/no_such_bench.py does not exist"),
])
def test_a_broken_command_is_caught(readme, snippet, expected):
    problems = command_problems(readme + "\n" + snippet)
    assert len(problems) == 1 and expected in problems[0], problems
