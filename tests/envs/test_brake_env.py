"""``actuation="brake"`` in both env ids (issue 21): the checkers, the released brake as the
passive damper, the brake's info keys and histories, and bad input. The physics' own oracles
are in ``tests/physics/test_brake.py``."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import damper_env
from damper_env.envs.cycle_batch import BRAKE_HISTORY_KEYS

ENV_IDS = ("damper_env/SemiActiveDamper-v0", damper_env.CYCLE_ENV_ID)


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_checkers_are_clean(env_id):
    from stable_baselines3.common.env_checker import check_env as sb3_check

    check_env(gym.make(env_id, actuation="brake").unwrapped, skip_render_check=True)
    sb3_check(gym.make(env_id, actuation="brake"), warn=True)


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_released_brake_is_the_passive_damper(env_id):
    """No clamp force (a mean action of -1, no harmonics) gives the passive env's tips, forces and
    rewards bit for bit."""
    kw = {"excitation_frequency": 23.5}
    brake, passive = gym.make(env_id, actuation="brake", **kw), gym.make(env_id, actuation="passive", **kw)
    _, ib = brake.reset(seed=2)
    _, ip = passive.reset(seed=2)
    release = np.zeros(brake.action_space.shape, np.float32)
    release[0] = -1.0
    for _ in range(5):
        _, rb, *_, ib = brake.step(release)
        _, rp, *_, ip = passive.step(release)
        assert rb == rp
        for k in ("tip_displacement", "normal_force", "friction_force", "radial_load"):
            np.testing.assert_array_equal(ib[k], ip[k], err_msg=k)
        assert ib["brake_force"] == 0.0 and ib["energy"]["brake"] == 0.0 and ib["actuator_command"] == 0.0


def test_brake_info_and_histories():
    env = gym.make(damper_env.CYCLE_ENV_ID, actuation="brake", excitation_frequency=23.5)
    env.reset(seed=0)
    rng = np.random.default_rng(1)
    work = []
    states = set()
    for _ in range(12):
        *_, info = env.step(rng.uniform(-1, 1, env.action_space.shape).astype(np.float32))
        work.append(info["actuator_work"])
        assert info["energy"]["brake"] == -info["actuator_work"]
        for k in BRAKE_HISTORY_KEYS:
            assert info[k].shape == (info["cycle_steps"],)
        states |= set(info["brake_state_history"].tolist())
        held = info["brake_state_history"] == 1.0
        mu_b = env.unwrapped.cfg.scenario.brake.friction_coefficient
        # the load command history is the clamp command, in [0, F_b,max]
        assert np.all((info["load_command_history"] >= 0) & (info["load_command_history"] <= env.unwrapped.max_load))
        assert np.all(np.abs(info["brake_force_history"][~held]) <= mu_b * env.unwrapped.max_load + 1e-9)
    assert np.all(np.diff([0.0] + work) <= 0.0) and work[-1] < 0.0  # it dissipates, and never gives back
    assert states >= {1.0} and len(states) >= 2  # it sticks and slips


def test_bad_brake_input():
    with pytest.raises(ValueError, match=r"physics\['brake'\]=\{'friction_coefficient': 0.5\} needs actuation='brake'"):
        gym.make(damper_env.CYCLE_ENV_ID, physics={"brake": {"friction_coefficient": 0.5}})
    with pytest.raises(TypeError, match=r"unknown physics parameter brake.mu; known: \['damping_ratio'"):
        gym.make(damper_env.CYCLE_ENV_ID, actuation="brake", physics={"brake": {"mu": 0.5}})
    with pytest.raises(ValueError, match=r"BrakeParams.max_clamp=-1.0 is outside the allowed range"):
        gym.make(damper_env.CYCLE_ENV_ID, actuation="brake", physics={"brake": {"max_clamp": -1.0}})
    with pytest.raises(ValueError, match=r"actuation='brake' sets a clamp force, so it takes feedforward=None"):
        gym.make(damper_env.CYCLE_ENV_ID, actuation="brake", feedforward="lookup")
    with pytest.raises(ValueError, match=r"actuation='brakes' must be 'semi-active', 'dissipative', 'passive' or 'brake'"):
        gym.make(damper_env.CYCLE_ENV_ID, actuation="brakes")
    env = gym.make(damper_env.CYCLE_ENV_ID, actuation="brake", physics={"brake": {"friction_coefficient": 0.5}})
    assert env.unwrapped.cfg.scenario.brake.friction_coefficient == 0.5
