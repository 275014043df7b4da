"""Every key of both envs' info is in the README's info table, and every key there exists."""

import pytest
from readme_checks import INFO_ENVS, actual_info_keys, documented_info_keys, info_problems, readme_path


@pytest.fixture(scope="module")
def readme():
    return readme_path().read_text()


@pytest.fixture(scope="module")
def actual():
    return {e: set(actual_info_keys(e)) for e in INFO_ENVS}


def test_info_table_matches_both_envs(readme, actual):
    problems = info_problems(readme, actual)
    assert not problems, "\n".join(problems)


def test_the_table_documents_nested_energy_keys(readme):
    doc = documented_info_keys(readme)
    for env_id in INFO_ENVS:
        assert {"energy.input", "energy.friction", "energy.material", "energy.stored"} <= doc[env_id]


def _row(readme, key):
    return next(ln for ln in readme.splitlines() if ln.startswith(f"| `{key}` |"))


@pytest.mark.parametrize("key", ["cycle_steps", "energy[\"stored\"]", "tip_amplitude_sq", "time"])
def test_a_dropped_row_is_caught(readme, actual, key):
    broken = readme.replace(_row(readme, key) + "\n", "", 1)
    problems = info_problems(broken, actual)
    flat = key.replace('["', ".").replace('"]', "")
    assert problems and all(f"info key {flat!r} is not in the README" in p for p in problems), problems


def test_a_key_marked_absent_is_caught(readme, actual):
    row = _row(readme, "reward_stress")
    broken = readme.replace(row, row.rsplit("|", 2)[0] + "| — |", 1)
    assert info_problems(broken, actual) == [
        "damper_env/SemiActiveDamperCycle-v0: info key 'reward_stress' is not in the README's info table"]


def test_a_key_that_no_longer_exists_is_caught(readme, actual):
    row = _row(readme, "cycle")
    broken = readme.replace(row, row + "\n| `cycle_phase` | rad | — | phase at the end of the cycle |", 1)
    assert info_problems(broken, actual) == [
        "damper_env/SemiActiveDamperCycle-v0: the README documents info key 'cycle_phase', which the env no "
        "longer returns"]


def test_a_missing_table_is_caught(readme, actual):
    broken = readme.replace("<!-- info-keys -->", "", 1)
    assert info_problems(broken, actual) == ["no <!-- info-keys --> ... <!-- /info-keys --> table in the README"]
