"""Replay of the golden rollouts (``tests/golden/harness.py``): a regression check, not an oracle.

On the machine and library versions that recorded them (``fingerprint.json``) every array
must be bit-identical, except the reward terms, which may differ by rounding since the two
reward formulas were merged into one (issue 17: 1e-12 relative). On another CPU or other
library versions, BLAS and numba may round differently in the last bit, and a stick-slip
transition can then fall on the other side of a bisection point, so there the check is
loose (1e-6 relative to each array's scale): it still catches any change of behaviour.

The per-cycle modes' harmonic features are computed in the compiled core since issue 20,
summed in sample order instead of numpy's: their mean squares and reward terms may move at
rounding level (1e-9 relative, the issue's bound; 8e-16 measured) and the float32
observation by one float32 rounding (1e-6); their physics stays bit for bit.
"""

from __future__ import annotations

import json
import math

import harness
import numpy as np
import pytest

GOLDEN = np.load(harness.ROLLOUTS)
SAME_MACHINE = json.loads(harness.FINGERPRINT.read_text()) == harness.fingerprint()
MODES = sorted({k.split("/", 1)[0] for k in GOLDEN.files})


@pytest.fixture(scope="module")
def replay(tmp_path_factory):
    data = np.load(harness.replay_fresh(tmp_path_factory.mktemp("golden")))
    out: dict = {}
    for k in data.files:
        mode, key = k.split("/", 1)
        out.setdefault(mode, {})[key] = data[k]
    return out


#: the per-cycle modes' keys that the compiled features compute (see the module docstring)
CYCLE_FEATURE_KEYS = ("info.mean_square_tip", "info.mean_square_root_stress")


def _tolerance(key: str) -> float:
    if not SAME_MACHINE:
        return 1e-6
    mode, leaf = key.split("/", 1)
    if mode.startswith("cycle_"):
        if leaf == "obs":
            return 1e-6
        if leaf in CYCLE_FEATURE_KEYS or leaf in harness.REWARD_KEYS:
            return 1e-9
    if any(leaf == r or leaf.endswith(r.removeprefix("info")) and leaf.startswith("info") for r in harness.REWARD_KEYS):
        return 1e-12
    return 0.0


def _compare(key: str, got: np.ndarray, want: np.ndarray) -> None:
    assert got.shape == want.shape, f"{key}: shape {got.shape} != golden {want.shape}"
    tol = _tolerance(key)
    if tol == 0.0 or want.dtype.kind in "biu":
        assert np.array_equal(got, want), (
            f"{key}: not bit-identical, max |diff| {np.max(np.abs(got.astype(float) - want.astype(float)))}")
    else:
        scale = max(float(np.max(np.abs(want))), np.finfo(float).tiny)
        err = float(np.max(np.abs(got - want))) / scale if got.size else 0.0
        assert err <= tol, f"{key}: relative difference {err:.3g} > {tol:g}"


@pytest.mark.parametrize("mode", MODES)
def test_rollout_matches_golden(replay, mode):
    want = {k.split("/", 1)[1]: GOLDEN[k] for k in GOLDEN.files if k.startswith(mode + "/")}
    got = replay[mode]
    assert sorted(got) == sorted(want), f"{mode}: keys differ: {sorted(set(got) ^ set(want))}"
    for key in sorted(want):
        _compare(f"{mode}/{key}", np.asarray(got[key]), want[key])


#: summary.json fields that are not numbers of the physics or of a policy
_VOLATILE = ("wall_time_s", "started", "finished", "out", "command", "git", "versions")


def _numbers(obj, prefix=""):
    if isinstance(obj, dict):
        for k, v in obj.items():
            if k not in _VOLATILE:
                yield from _numbers(v, f"{prefix}.{k}")
    elif isinstance(obj, list):
        for i, v in enumerate(obj):
            yield from _numbers(v, f"{prefix}[{i}]")
    elif isinstance(obj, (int, float)) and not isinstance(obj, bool):
        yield prefix, float(obj)


def _rows_by_name(summary: dict) -> dict:
    rows = {"controller " + r["name"]: r for r in summary["controllers"]}
    rows.update({"group " + g["name"]: g for g in summary["groups"]})
    rows["settings"] = summary["settings"]
    return rows


@pytest.mark.slow
def test_evaluate_quick_matches_golden(tmp_path):
    """``evaluate.py --quick`` on a committed model: every number of every row as recorded
    (fields may be added, none lost)."""
    want = _rows_by_name(json.loads(harness.EVAL_SUMMARY.read_text()))
    got = _rows_by_name(harness.evaluate_quick(tmp_path))
    assert sorted(got) == sorted(want)
    tol = 0.0 if SAME_MACHINE else 1e-6
    for name in want:
        w, g = dict(_numbers(want[name])), dict(_numbers(got[name]))
        assert set(w) <= set(g), f"{name}: fields lost {sorted(set(w) - set(g))}"
        for k in w:
            ok = (w[k] == g[k]) or (math.isnan(w[k]) and math.isnan(g[k])) or \
                abs(w[k] - g[k]) <= tol * max(abs(w[k]), 1e-30)
            assert ok, f"{name}{k}: {g[k]!r} != golden {w[k]!r}"
