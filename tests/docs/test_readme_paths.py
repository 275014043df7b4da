"""Every repository path the README names in code exists (globs match, {a,b} expanded);
output folders made at run time (logs/, results/, logs_tip/, ...) are not checked."""

import pytest
from readme_checks import path_problems, readme_path, readme_paths


@pytest.fixture(scope="module")
def readme():
    return readme_path().read_text()


def test_readme_paths_exist(readme):
    problems = path_problems(readme)
    assert not problems, "\n".join(problems)


def test_the_key_files_are_checked(readme):
    paths = readme_paths(readme)
    for p in ("docs/results/summary.json", "agents/hyperparams/sac.yml", "docs/results/models/sac_seed*"):
        assert p in paths


@pytest.mark.parametrize("snippet, expected", [
    ("See `docs/results/no_such_summary.json`.", "docs/results/no_such_summary.json does not exist"),
    ("`agents/hyperparams/{sac,a2c}.yml`", "agents/hyperparams/a2c.yml does not exist"),
    ("`python evaluate.py --models docs/results/models/tip_seed*`", "docs/results/models/tip_seed* does not exist"),
    ("```bash\npython benchmarks/bench_gpu.py\n```\n", "benchmarks/bench_gpu.py does not exist"),
])
def test_a_missing_path_is_caught(readme, snippet, expected):
    problems = path_problems(readme + "\n" + snippet)
    assert len(problems) == 1 and expected in problems[0], problems


def test_run_time_outputs_are_not_checked(readme):
    extra = "`logs_tip/sac/*`, `results/summary.json`, `/tmp/tip_only/docs/x`, `{log-dir}/{algo}/seeds_summary.json`"
    assert path_problems(readme + "\n" + extra) == []
