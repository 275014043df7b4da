"""The env's ``feedforward`` action mode against the controller it reproduces.

Oracle: the synchronous-modulation law of ``agents.controllers`` driving the plain env
(a second implementation of the same load schedule), and the documented map
P_cmd = N0 + A cos(theta + phi) + a max_load / 2, saturated to [0, max_load].
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from agents.controllers import SynchronousModulation  # noqa: E402
from damper_env.envs.vector import DamperVectorEnv  # noqa: E402

FF = {"mean": 11843.5, "amplitude": 3947.8, "phase": 3.665}
FREQS = [23.0, 23.6, 26.0]


def _vec(**kw):
    return DamperVectorEnv(len(FREQS), max_episode_steps=None, warmup=0.1, **kw)


def _reset(env, seed):
    """Reset, then put sub-env i at FREQS[i] (as agents.evaluation does); the observation."""
    env.reset(seed=seed)
    for i, f in enumerate(FREQS):
        env.reset_index(i, options={"excitation_frequency": f})
    return env.sim.observation()


def test_zero_residual_equals_the_synchronous_law():
    law = SynchronousModulation(**FF)
    plain, ff = _vec(), _vec(feedforward=FF)
    o1, o2 = _reset(plain, 4), _reset(ff, 4)
    np.testing.assert_array_equal(o1, o2)
    for k in range(300):
        s1 = plain.step(law(o1.astype(np.float64))[:, None])
        s2 = ff.step(np.zeros((len(FREQS), 1), np.float32))
        o1, o2 = s1[0], s2[0]
        # float32 observations: the two round-off paths may differ by one ulp
        np.testing.assert_allclose(o2, o1, rtol=1e-6, atol=1e-6, err_msg=f"obs at step {k}")
        np.testing.assert_allclose(s2[1], s1[1], rtol=1e-7, err_msg=f"reward at step {k}")
        np.testing.assert_allclose(s2[4]["actuator_command"], s1[4]["actuator_command"], rtol=1e-7)


def test_residual_shifts_and_saturates_the_command():
    env = _vec(feedforward=FF)
    obs = _reset(env, 1)
    p_max = env.sim.max_load
    saturated = False
    for a in (0.3, -0.2, 1.0, -1.0, 1.0, 1.0):
        theta_c, theta_s = obs[:, 6].astype(float), obs[:, 5].astype(float)
        base = FF["mean"] + FF["amplitude"] * (theta_c * math.cos(FF["phase"]) - theta_s * math.sin(FF["phase"]))
        expect = np.clip(base + float(np.float32(a)) * p_max / 2, 0.0, p_max)
        obs, _, _, _, info = env.step(np.full((len(FREQS), 1), a, np.float32))
        np.testing.assert_allclose(info["actuator_command"], expect, rtol=1e-12)
        saturated |= bool(np.any(expect == p_max))
    assert saturated  # the saturation branch was exercised


def test_command_follows_the_schedule_over_a_cycle():
    # with a = 0 the command is N0 + A cos(theta + phi): centred on N0, range 2 A over a cycle
    env = _vec(feedforward=FF)
    _reset(env, 0)
    cmds = []
    for _ in range(50):  # 50 ms > one period at 22 Hz
        cmds.append(env.step(np.zeros((len(FREQS), 1), np.float32))[4]["actuator_command"])
    cmds = np.array(cmds)
    # sampled every 1 ms, a cosine's extremes are missed by at most 1 - cos(pi f dt) < 0.4 %
    mid = 0.5 * (cmds.max(0) + cmds.min(0))
    np.testing.assert_allclose(mid, FF["mean"], atol=0.004 * FF["amplitude"])
    np.testing.assert_allclose(np.ptp(cmds, axis=0), 2 * FF["amplitude"], rtol=0.004)


@pytest.mark.parametrize(
    "ff, match",
    [
        ({"mean": 1e4, "amplitude": 1e3}, "feedforward"),
        ({"mean": 1e4, "amplitude": 1e3, "phase": 0.0, "x": 1}, "feedforward"),
        ([1e4, 1e3, 0.0], "feedforward"),
        ({"mean": -1.0, "amplitude": 1e3, "phase": 0.0}, "feedforward.mean"),
        ({"mean": 1e4, "amplitude": math.nan, "phase": 0.0}, "feedforward.amplitude"),
        ({"mean": 1e4, "amplitude": 1e3, "phase": math.inf}, "feedforward.phase"),
    ],
)
def test_bad_feedforward_is_rejected(ff, match):
    with pytest.raises(ValueError, match=match):
        _vec(feedforward=ff)


def test_feedforward_needs_semi_active():
    with pytest.raises(ValueError, match="feedforward.*semi-active"):
        _vec(feedforward=FF, actuation="passive")
