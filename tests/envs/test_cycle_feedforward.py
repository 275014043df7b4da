"""The per-cycle env's ``feedforward`` table: the agent's action as a residual on a lookup table.

Oracles: the lookup-table controller ``agents.policies.ScheduleTablePolicy`` driving the plain
env (it reads the frequency from the observation, and shares the table parsing and the
nearest lookup, which ``tests/agents/test_schedule_table.py`` checks against schedules
computed by hand), and the documented composition clip(table + clip(residual)).
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import damper_env  # noqa: F401  (registers the envs)
from agents.policies import ScheduleTablePolicy
from agents.schedule_oracle import LOOKUP_PATH, load_table
from damper_env import CYCLE_ENV_ID
from damper_env.envs import DamperCycleVectorEnv
from damper_env.envs.feedforward import LOOKUP_TABLE_PATH

WARM = 0.1
FREQS = [22.4, 23.33, 23.71, 26.0]


def _pair(**kw):
    ff = gym.make(CYCLE_ENV_ID, warmup=WARM, feedforward="lookup", **kw).unwrapped
    plain = gym.make(CYCLE_ENV_ID, warmup=WARM, **kw).unwrapped
    return ff, plain


def test_the_named_table_is_the_lookup_controllers():
    assert LOOKUP_PATH == LOOKUP_TABLE_PATH


@pytest.mark.parametrize("f", FREQS)
def test_zero_residual_plays_the_lookup_table_bit_for_bit(f):
    """The zero action of feedforward="lookup" is the ScheduleTablePolicy's action in the plain
    env: observations and rewards equal, bit for bit, over 6 decisions."""
    ff, plain = _pair(excitation_frequency=f)
    table = ScheduleTablePolicy(load_table(LOOKUP_PATH), plain)
    o1, _ = ff.reset(seed=5)
    o2, _ = plain.reset(seed=5)
    for _ in range(6):
        o1, r1, *_ = ff.step(np.zeros(5, np.float32))
        o2, r2, *_ = plain.step(np.clip(table(o2)[0], -1, 1))
        np.testing.assert_array_equal(o1, o2)
        assert r1 == r2


def test_residual_adds_to_the_table_and_is_clipped():
    """A residual r plays clip(table + clip(r)) in the plain env, including saturation at both ends."""
    ff, plain = _pair(excitation_frequency=23.4, contexts={"excitation_amplitude": 60.0})
    table = ScheduleTablePolicy(load_table(LOOKUP_PATH), plain)
    rng = np.random.default_rng(0)
    o1, _ = ff.reset(seed=2)
    o2, _ = plain.reset(seed=2)
    for _ in range(5):
        r = rng.uniform(-1.6, 1.6, 5)  # beyond the action space: clipped first
        o1, r1, *_, i1 = ff.step(r)
        total = np.clip(table(o2)[0] + np.clip(r, -1, 1), -1, 1)
        o2, r2, *_, i2 = plain.step(total)
        np.testing.assert_array_equal(o1, o2)
        assert r1 == r2 and i1["context"] == i2["context"]
        np.testing.assert_array_equal(o1[11:16], total.astype(np.float32))  # the previous action is what played


def test_vector_env_with_feedforward_plays_each_frequency_s_table_entry():
    """Sub-envs at four frequencies, the zero residual: each equals its single plain env under the table."""
    venv = DamperCycleVectorEnv(num_envs=len(FREQS), max_episode_steps=None, warmup=WARM, feedforward="lookup")
    venv.reset_many([1] * len(FREQS), [{"excitation_frequency": f} for f in FREQS])
    plain = [gym.make(CYCLE_ENV_ID, warmup=WARM).unwrapped for _ in FREQS]
    obs = [e.reset(seed=1, options={"excitation_frequency": f})[0] for e, f in zip(plain, FREQS)]
    table = ScheduleTablePolicy(load_table(LOOKUP_PATH), plain[0])
    for _ in range(3):
        vo, vr, *_ = venv.step(np.zeros((len(FREQS), 5)))
        for i, e in enumerate(plain):
            obs[i], r, *_ = e.step(np.clip(table(obs[i])[0], -1, 1))
            np.testing.assert_array_equal(vo[i], obs[i])
            assert vr[i] == r


def test_checker_is_clean_with_feedforward():
    from gymnasium.utils.env_checker import check_env

    check_env(gym.make(CYCLE_ENV_ID, warmup=WARM, feedforward="lookup", contexts="envelope").unwrapped,
              skip_render_check=True)


@pytest.mark.parametrize("value, match", [
    ("table", r"feedforward='table' must be None, one of \['lookup'\]"),
    ([1, 2], r"must be None, one of \['lookup'\] or a non-empty dict"),
    ({}, r"non-empty dict"),
    ({-23.0: {"mean": 1e4}}, r"frequency -23.0 must be a positive finite number of Hz"),
    ({"x": {"mean": 1e4}}, r"frequency 'x' must be a positive finite number"),
    ({23.0: {"cos": [1.0]}}, r"table\[23.0\] .* must be a dict with 'mean'"),
    ({23.0: {"mean": 1e4, "cos": [1.0] * 3, "sin": [0.0] * 3}}, r"at most harmonics=2"),
    ({23.0: {"mean": float("nan")}}, r"every load must be a finite number"),
    ({23.0: {"mean": 1e4}, "23.0": {"mean": 2e4}}, r"repeated frequency"),
])
def test_bad_feedforward_is_refused(value, match):
    with pytest.raises(ValueError, match=match):
        gym.make(CYCLE_ENV_ID, feedforward=value)
    with pytest.raises(ValueError, match=match):
        DamperCycleVectorEnv(num_envs=2, feedforward=value)


def test_a_dict_table_from_yaml_keys_equals_the_named_one():
    """String keys (as YAML or JSON give them) are frequencies in Hz."""
    t = load_table(LOOKUP_PATH)
    a = gym.make(CYCLE_ENV_ID, warmup=WARM, excitation_frequency=23.6, feedforward={str(k): v for k, v in t.items()})
    b = gym.make(CYCLE_ENV_ID, warmup=WARM, excitation_frequency=23.6, feedforward="lookup")
    a.reset(seed=0)
    b.reset(seed=0)
    np.testing.assert_array_equal(a.step(np.zeros(5))[0], b.step(np.zeros(5))[0])
