"""optimal_periodic_schedule: the HBM optimum improves on its starts and holds in time."""

from __future__ import annotations

import math

import pytest

from damper_env.hbm import steady_state
from damper_env.hbm.oracle import optimal_periodic_schedule
from damper_env.hbm.verify import time_response

N0, A, PHI = 15791.367041742977, 7895.683520871488, 0.5235987755982988


def test_optimum_improves_and_is_verified_in_time():
    f = 23.3
    tuned = [N0, A * math.cos(PHI), -A * math.sin(PHI), 0.0, 0.0]
    r = optimal_periodic_schedule(f, starts=[tuned], max_evaluations=80)
    start = steady_state(f, schedule={"mean": tuned[0], "cos": tuned[1:2], "sin": tuned[2:3]})
    assert r.hbm_tip_amplitude.max() < start.max_tip_amplitude
    # verified by time marching from the settled start: the HBM's number holds (2 %) ...
    assert r.time_max_tip_amplitude == pytest.approx(r.hbm_tip_amplitude.max(), rel=0.02)
    # ... and it beats the passive damper and the tuned law in time as well
    assert r.time_max_tip_amplitude < time_response(f)["tip_amplitude"].max()
    assert r.time_max_tip_amplitude < time_response(f, schedule={"mean": tuned[0], "cos": tuned[1:2],
                                                                  "sin": tuned[2:3]})["tip_amplitude"].max()
    assert set(r.schedule) == {"mean", "cos", "sin"} and len(r.schedule["cos"]) == 2


def test_bad_starts():
    with pytest.raises(ValueError, match="starts must be vectors"):
        optimal_periodic_schedule(23.3, starts=[[1.0, 2.0]], verify=False)
    with pytest.raises(ValueError, match="max_evaluations=0 is outside"):
        optimal_periodic_schedule(23.3, max_evaluations=0, verify=False)
