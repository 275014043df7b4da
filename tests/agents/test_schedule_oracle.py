"""The optimal_periodic_schedule table builder (``agents.schedule_oracle``): its legs, its
resume and its lookup by physics. The search itself is ``damper_env.hbm.oracle``'s
(tests/hbm/test_oracle.py)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from agents import schedule_oracle as so
from damper_env.hbm.design import evaluation_grid


@pytest.mark.parametrize("workers", [1, 2])
def test_legs_cover_every_frequency_once_and_walk_away_from_the_resonance(workers):
    freqs = evaluation_grid()[0]
    legs = so._legs(freqs, workers)
    flat = [f for leg in legs for f in leg]
    assert sorted(flat) == sorted(freqs.tolist())
    assert legs[0][0] == 23.6  # the first leg starts at the passive peak
    if workers == 2:
        assert legs[1][0] == 23.7 and np.all(np.diff(legs[1]) > 0)


def test_resume_keeps_the_saved_frequencies_and_solves_nothing_when_all_are_done(tmp_path):
    out = tmp_path / "table.json"
    rows = [{"frequency_hz": f, "schedule_N": {"mean": 1e4 + f, "cos": [1.0, 2.0], "sin": [3.0, 4.0]},
             "wall_time_s": 1.0} for f in (23.0, 23.5)]
    (tmp_path / "table.json.0.part").write_text(json.dumps(rows[:1]))
    (tmp_path / "table.json.1.part").write_text(json.dumps(rows[1:]))
    t = so.build_table({}, [23.5, 23.0], workers=2, out=out, resume=True)
    assert t["frequencies_hz"] == [23.0, 23.5]
    assert not list(tmp_path.glob("*.part"))
    table = so.load_table(out)
    assert table[23.5]["mean"] == 1e4 + 23.5


def test_the_committed_table_covers_the_evaluation_grid_in_the_default_physics():
    path = so.table_path_for({})
    assert path is not None and path == so.TABLE_PATH
    table = so.load_table(path)
    assert set(evaluation_grid()[0].tolist()) <= set(table)
    assert so.table_path_for({"damper_mass": 0.3}) is None


def test_physics_the_hbm_cannot_take_is_refused():
    with pytest.raises(ValueError, match="no HBM counterpart"):
        so.hbm_arguments({"actuation": "dissipative"})
