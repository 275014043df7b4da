"""The per-cycle env's ``feedforward`` table: the agent's action as a residual on a lookup table.

Oracles: the lookup-table controller ``agents.policies.ScheduleTablePolicy`` driving the plain
env (it reads the frequency from the observation, and shares the table parsing and the
nearest lookup, which ``tests/agents/test_schedule_table.py`` checks against schedules
computed by hand), and the documented composition clip(table + clip(residual)).
"""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest

import damper_env  # noqa: F401  (registers the envs)
from agents.policies import ScheduleTablePolicy
from agents.schedule_oracle import LOOKUP_PATH, load_table
from damper_env import CYCLE_ENV_ID
from damper_env.envs import DamperCycleVectorEnv
from damper_env.envs.feedforward import (
    LEVEL_EVERY,
    LOOKUP_TABLE_PATH,
    _nearest_crossing,
    clipped_schedule,
    feasible_schedule,
    scaled_actions,
    schedule_waveform,
)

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
    ("table", r"feedforward='table' must be None, one of \['lookup', 'adaptive_lookup', 'gain_lookup', 'identify_lookup', 'identify_lookup_mu_k', 'identify_lookup_dense', 'identify_lookup_low_mu'\]"),
    ([1, 2], r"must be None, one of \['lookup', 'adaptive_lookup', 'gain_lookup', 'identify_lookup', 'identify_lookup_mu_k', 'identify_lookup_dense', 'identify_lookup_low_mu'\] or a non-empty dict"),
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


# ------------------------------------------------------------------ clipped_schedule
def _clipped_cosine(m, a, p_max):
    """Closed form of min(m + a cos theta, p_max) (a > 0, m < p_max < m + a): its mean and its
    cos theta and cos 2 theta coefficients. The excess a (cos theta - cos alpha) over
    |theta| < alpha, alpha = arccos((p_max - m) / a), integrated term by term."""
    al = math.acos((p_max - m) / a)
    s, c = math.sin(al), math.cos(al)
    mean = m - a / math.pi * (s - al * c)
    c1 = a - a / math.pi * (al - s * c)
    c2 = -a / math.pi * (s + math.sin(3 * al) / 3 - c * math.sin(2 * al))
    return mean, c1, c2


@pytest.mark.parametrize("m, a", [(15e3, 12e3), (20e3, 6e3), (21e3, 17e3)])
def test_clipped_schedule_matches_the_closed_form_of_a_clipped_cosine(m, a):
    p_max = 23.7e3
    mean, c1, c2 = _clipped_cosine(m, a, p_max)
    r = clipped_schedule({"mean": m, "cos": [a, 0.0], "sin": [0.0, 0.0]}, p_max)
    np.testing.assert_allclose([r["mean"], r["cos"][0], r["cos"][1]], [mean, c1, c2], rtol=0, atol=1e-7 * a)
    np.testing.assert_allclose(r["sin"], 0.0, atol=1e-7 * a)
    # the same waveform a quarter cycle later (sin theta): cos theta -> sin theta, cos 2 theta -> -cos 2 theta
    r = clipped_schedule({"mean": m, "cos": [0.0, 0.0], "sin": [a, 0.0]}, p_max)
    np.testing.assert_allclose([r["mean"], r["sin"][0], r["cos"][1]], [mean, c1, -c2], rtol=0, atol=1e-7 * a)
    # clipped below at zero instead: the mirror image, m' = p_max - m
    r = clipped_schedule({"mean": p_max - m, "cos": [-a, 0.0], "sin": [0.0, 0.0]}, p_max)
    np.testing.assert_allclose([r["mean"], r["cos"][0], r["cos"][1]], [p_max - mean, -c1, -c2], rtol=0,
                               atol=1e-7 * a)


def test_clipped_schedule_keeps_a_schedule_inside_the_range():
    s = {"mean": 9e3, "cos": [3e3, -1e3], "sin": [2e3, 5e2]}
    assert clipped_schedule(s, 23.7e3) == s


@pytest.mark.parametrize("bad", [0.0, -1.0, math.nan, math.inf])
def test_clipped_schedule_rejects_a_bad_max_load(bad):
    with pytest.raises(ValueError, match="max_load=.* must be a positive finite number of N"):
        clipped_schedule({"mean": 1e3}, bad)


def test_feasible_schedule_is_inside_the_range_and_a_fixed_point():
    """A schedule far outside the range (peak 37.6 kN, the nominal table's kind at 23 Hz) comes
    back inside [0, max_load] at every sample, and a schedule inside is its own feasible one."""
    p_max = 23.7e3
    s = {"mean": 21e3, "cos": [-6.2e3, 9.3e3], "sin": [0.5e3, 4.6e3]}
    assert schedule_waveform(s)[1].max() > 1.5 * p_max
    r = feasible_schedule(s, p_max)
    p = schedule_waveform(r)[1]
    assert p.min() >= 0.0 and p.max() <= p_max
    assert p.max() > 0.999 * p_max  # it is not shrunk to the mean: the range is used
    assert feasible_schedule(r, p_max) == r
    with pytest.raises(ValueError, match="iterations=0 must be an int >= 1"):
        feasible_schedule(s, p_max, iterations=0)


# ------------------------------------------------------------------ the level-adaptive table
def _adaptive_gains(amplitude: float, freqs, cycles: int) -> np.ndarray:
    """Each frequency's feedforward gain after ``cycles`` decisions of the zero residual at the
    excitation level ``amplitude`` (N/m), from the evaluation's settled start."""
    venv = DamperCycleVectorEnv(num_envs=len(freqs), max_episode_steps=None, feedforward="adaptive_lookup",
                                contexts={"excitation_amplitude": amplitude})
    venv.reset_many([0] * len(freqs), [{"excitation_frequency": f} for f in freqs])
    b, rows = venv.batch, np.arange(len(freqs))
    for _ in range(cycles):
        b.play(b.agent_actions(np.zeros((len(freqs), b.n_act)), rows), rows)
    return b.ff_gain.copy()


@pytest.mark.parametrize("amplitude, level", [(120.0, 1.0), (60.0, 0.5), (30.0, 0.25)])
def test_adaptive_table_finds_the_excitation_level(amplitude, level):
    """Homogeneity is the oracle: at an excitation level lambda the response to the table times
    lambda (the ceiling times lambda) is lambda times the nominal one, so the nominal calibration
    gives the level back. Away from the frequencies where the estimate is known to fail (the
    saturated entries at 23.0-23.2 Hz and a slow drift at 24.0 and 24.75 Hz: the README), the
    gain settles within 2 % of lambda (gravity on: homogeneity holds to about 1e-3)."""
    g = _adaptive_gains(amplitude, [22.5, 23.45, 23.62, 24.4], 7 * LEVEL_EVERY)
    np.testing.assert_allclose(g, level, rtol=0.02)


def test_adaptive_table_starts_as_the_nominal_table_and_lowers_the_ceiling():
    """Before its first estimate the adaptive table plays the nominal table bit for bit; after it,
    the commanded load never exceeds the gain's share of the actuator's range."""
    kw = dict(excitation_frequency=23.45, contexts={"excitation_amplitude": 60.0})
    plain, adaptive = gym.make(CYCLE_ENV_ID, feedforward="lookup", **kw), gym.make(
        CYCLE_ENV_ID, feedforward="adaptive_lookup", **kw)
    plain.reset(seed=1)
    adaptive.reset(seed=1)
    zero = np.zeros(plain.action_space.shape, np.float32)
    for k in range(1, LEVEL_EVERY):  # the reset's cycle is the first of LEVEL_EVERY
        o1, *_ = plain.step(zero)
        o2, *_, i2 = adaptive.step(zero)
        np.testing.assert_array_equal(o1, o2)
        assert (i2["feedforward_gain"] == 1.0) == (k < LEVEL_EVERY - 1)
    p_max = adaptive.unwrapped.batch.sim.max_load
    for _ in range(3 * LEVEL_EVERY):
        gain = adaptive.unwrapped.batch.ff_gain[0]  # the gain this cycle plays (info has the next one)
        *_, info = adaptive.step(zero)
    assert 0.4 < gain < 0.6
    assert info["load_command_history"].max() <= gain * p_max * (1 + 1e-12)


def test_scaled_actions_scale_every_load():
    """The action of a schedule with every load times g: the mean through a = 2 P / max_load - 1."""
    a = np.array([[0.2, 0.1, -0.3, 0.05, 0.0]])
    g = np.array([0.5])
    out = scaled_actions(a, g)
    assert out[0, 0] == pytest.approx(0.5 * 1.2 - 1.0)  # P = 0.6 max_load -> 0.3 max_load
    np.testing.assert_allclose(out[0, 1:], 0.5 * a[0, 1:])


def test_nearest_crossing_picks_the_branch_nearest_the_reference():
    """A curve that falls, rises and falls again crosses a level three times: the crossing nearest
    the reference is taken; a level above or below every value takes the matching end."""
    x = np.array([0.0, 1.0, 2.0, 3.0])
    y = np.array([3.0, 1.0, 2.0, 0.0])
    assert _nearest_crossing(x, y, 1.5, 0.0) == pytest.approx(0.75)
    assert _nearest_crossing(x, y, 1.5, 1.6) == pytest.approx(1.5)
    assert _nearest_crossing(x, y, 1.5, 3.0) == pytest.approx(2.25)
    assert _nearest_crossing(x, y, 5.0, 2.0) == 0.0
    assert _nearest_crossing(x, y, -1.0, 0.0) == 3.0


def test_adaptive_table_refuses_level_normalized():
    with pytest.raises(ValueError, match="level_normalized"):
        gym.make(CYCLE_ENV_ID, feedforward="adaptive_lookup", level_normalized=True)


def test_play_cycles_refuses_a_ceiling_above_the_actuator_range():
    env = gym.make(CYCLE_ENV_ID)
    env.reset(seed=0)
    b = env.unwrapped.batch
    b.clip_load[:] = 2.0 * b.sim.max_load
    with pytest.raises(ValueError, match="clip_load"):
        env.step(np.zeros(env.action_space.shape, np.float32))


def test_gain_lookup_action_is_the_tables_gain():
    """``feedforward="gain_lookup"``: a one-number action; a = 1 plays the nominal table bit for bit,
    a = -1 the table times GAIN_ACTION_MIN with the command's ceiling lowered as much."""
    from damper_env.envs.feedforward import GAIN_ACTION_MIN, gain_for_action

    assert gain_for_action(1.0) == 1.0 and gain_for_action(-1.0) == pytest.approx(GAIN_ACTION_MIN)
    assert gain_for_action(0.0) == pytest.approx(math.sqrt(GAIN_ACTION_MIN))
    kw = dict(excitation_frequency=23.45)
    plain, gain = gym.make(CYCLE_ENV_ID, feedforward="lookup", **kw), gym.make(CYCLE_ENV_ID, feedforward="gain_lookup", **kw)
    assert gain.action_space.shape == (1,)
    plain.reset(seed=2)
    gain.reset(seed=2)
    for _ in range(3):
        o1, r1, *_ = plain.step(np.zeros(plain.action_space.shape, np.float32))
        o2, r2, *_, info = gain.step(np.ones(1, np.float32))
        np.testing.assert_array_equal(o1, o2)
        assert r1 == r2 and info["feedforward_gain"] == 1.0
    *_, info = gain.step(-np.ones(1, np.float32))
    p_max = gain.unwrapped.batch.sim.max_load
    assert info["load_command_history"].max() <= GAIN_ACTION_MIN * p_max * (1 + 1e-12)


def test_checker_is_clean_with_gain_lookup():
    from gymnasium.utils.env_checker import check_env
    from stable_baselines3.common.env_checker import check_env as sb3_check

    env = gym.make(CYCLE_ENV_ID, feedforward="gain_lookup", contexts="envelope")
    check_env(env.unwrapped, skip_render_check=True)
    sb3_check(env.unwrapped, warn=True)
    venv = DamperCycleVectorEnv(num_envs=3, feedforward="gain_lookup")
    venv.reset(seed=0)
    _, r, *_ = venv.step(np.zeros((3, 1), np.float32))
    assert r.shape == (3,)


def test_residual_scale_bounds_the_residual():
    """residual_scale s plays clip(table + s a): the same as the plain residual s a (s = 1/4 and a
    float32 action: s a is exact), bit for bit."""
    kw = dict(excitation_frequency=23.45, warmup=WARM, feedforward="lookup")
    scaled, plain = gym.make(CYCLE_ENV_ID, residual_scale=0.25, **kw), gym.make(CYCLE_ENV_ID, **kw)
    scaled.reset(seed=1)
    plain.reset(seed=1)
    a = np.random.default_rng(0).uniform(-1, 1, (5, 5)).astype(np.float32)
    for x in a:
        o1, r1, *_ = scaled.step(x)
        o2, r2, *_ = plain.step(0.25 * x)
        np.testing.assert_array_equal(o1, o2)
        assert r1 == r2


@pytest.mark.parametrize("kw, match", [
    ({"residual_scale": 0.5}, r"residual_scale=0.5 bounds a residual on a feedforward table.*feedforward=None"),
    ({"residual_scale": 0.5, "feedforward": "gain_lookup"}, r"feedforward='gain_lookup', whose action is not a"),
    ({"residual_scale": 0.0, "feedforward": "lookup"}, r"residual_scale=0.0 is outside the allowed range \(0.0, 1.0\]"),
    ({"residual_scale": 1.5, "feedforward": "lookup"}, r"residual_scale=1.5 is outside the allowed range"),
    ({"residual_scale": "0.5", "feedforward": "lookup"}, r"residual_scale='0.5' is a str, not a real number"),
])
def test_residual_scale_refuses_bad_values(kw, match):
    with pytest.raises(ValueError, match=match):
        gym.make(CYCLE_ENV_ID, **kw)
