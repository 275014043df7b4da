"""Bad arguments of the library benchmarks are refused before anything is simulated, with the
argument, its value and why in the message."""

from __future__ import annotations

import re
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "benchmarks"))

import identify_contexts  # noqa: E402
import library_choice  # noqa: E402


@pytest.mark.parametrize("argv, match", [
    (["--seed", "7"], r"--seed 7 is reserved"),
    (["--seed", "19"], r"--seed 19 is reserved"),
    (["--n", "0"], r"--n 0 must be a positive number of contexts"),
    (["--library", "identify_lookup_mu_k", "--compare", "identify_lookup_dense"],
     r"--compare identify_lookup_dense: its tables .* are not the first of identify_lookup_mu_k's"),
])
def test_library_choice_refuses(argv, match, capsys):
    with pytest.raises(SystemExit) as e:
        library_choice.main(argv)
    assert e.value.code == 2
    assert re.search(match, capsys.readouterr().err)


@pytest.mark.parametrize("seed", [11, 13, 15])
def test_identify_contexts_refuses_the_estimator_and_rule_seeds(seed, capsys):
    with pytest.raises(SystemExit):
        identify_contexts.main(["--held-out-seed", str(seed)])
    assert f"--held-out-seed={seed} draws the estimator's" in capsys.readouterr().err
