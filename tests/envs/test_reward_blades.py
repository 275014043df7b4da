"""The per-cycle env's ``reward_blades="max"``: the reward counts the larger blade.

Oracles: the env with the default ``"sum"`` on the same episode (the same observations, bit
for bit, since only the reward changes), the documented formula on the cycle's mean squares
in ``info``, and the invariant 2 max(a, b) >= a + b.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import damper_env  # noqa: F401  (registers the envs)
from damper_env import CYCLE_ENV_ID
from damper_env.envs import DamperCycleVectorEnv
from damper_env.envs.config import TIP_REF
from damper_env.physics.stress import STRESS_REF


@pytest.mark.parametrize("f", [23.0, 23.7, 25.0])
def test_max_counts_the_larger_blade_twice(f):
    kw = dict(stress_weight=1.0, excitation_frequency=f, warmup=0.2)
    mx = gym.make(CYCLE_ENV_ID, reward_blades="max", **kw)
    sm = gym.make(CYCLE_ENV_ID, **kw)
    mx.reset(seed=1)
    sm.reset(seed=1)
    rng = np.random.default_rng(4)
    for _ in range(5):
        a = rng.uniform(-0.5, 0.5, 5)
        o1, r1, *_, i1 = mx.step(a)
        o2, r2, *_, i2 = sm.step(a)
        np.testing.assert_array_equal(o1, o2)  # the physics and the observation do not change
        ms, mss = np.asarray(i2["mean_square_tip"]), np.asarray(i2["mean_square_root_stress"])
        assert i1["reward_vibration"] == pytest.approx(-2 * ms.max() / TIP_REF**2, rel=1e-12)
        assert i1["reward_stress"] == pytest.approx(-2 * mss.max() / STRESS_REF**2, rel=1e-12)
        assert i2["reward_vibration"] == pytest.approx(-ms.sum() / TIP_REF**2, rel=1e-12)
        assert r1 <= r2 + 1e-12  # 2 max(a, b) >= a + b


def test_vector_env_takes_reward_blades():
    n = 3
    venv = DamperCycleVectorEnv(num_envs=n, max_episode_steps=None, warmup=0.2, stress_weight=1.0, reward_blades="max")
    singles = [gym.make(CYCLE_ENV_ID, warmup=0.2, stress_weight=1.0, reward_blades="max") for _ in range(n)]
    venv.reset(seed=2)
    for i, e in enumerate(singles):
        e.reset(seed=2 + i)
    a = np.tile([0.1, 0.2, 0.0, 0.0, 0.1], (n, 1))
    _, r, *_ = venv.step(a)
    for i, e in enumerate(singles):
        assert e.step(a[i])[1] == r[i]


@pytest.mark.parametrize("value", ["mean", "MAX", None, 1, True])
def test_bad_reward_blades_is_refused(value):
    with pytest.raises(ValueError, match=r"reward_blades=.* must be one of \['sum', 'max'\]"):
        gym.make(CYCLE_ENV_ID, reward_blades=value)
    with pytest.raises(ValueError, match=r"reward_blades=.* must be one of \['sum', 'max'\]"):
        DamperCycleVectorEnv(num_envs=2, reward_blades=value)
