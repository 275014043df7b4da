"""The lookup-table controller (``agents.policies.ScheduleTablePolicy``): its frequency read
from the observation, its interpolation, its actions, and its bad input."""

import numpy as np
import pytest

from agents.policies import ScheduleTablePolicy
from damper_env.envs.cycle_vector import DamperCycleVectorEnv
from damper_env.envs.per_cycle import SemiActiveDamperCycleEnv

TABLE = {23.0: {"mean": 15000.0, "cos": [4000.0, 500.0], "sin": [-6000.0, 0.0]},
         24.0: {"mean": 10000.0, "cos": [1000.0], "sin": [-2000.0]},
         23.5: {"mean": 12000.0, "cos": [2000.0, -1000.0], "sin": [-3000.0, 800.0]}}


@pytest.fixture(scope="module")
def env():
    return SemiActiveDamperCycleEnv()


def _schedule_of(env, a):
    """(P0, c1, s1, c2, s2) in N of an action, by the env's documented action map."""
    m = env.max_load
    return np.array([(a[0] + 1) / 2 * m, *(np.asarray(a[1:]) * m / 2)])


@pytest.mark.parametrize("f", [22.4, 23.0, 23.37, 23.5, 23.81, 24.0, 26.0])
def test_the_frequency_is_read_from_the_observation(env, f):
    obs, _ = env.reset(seed=0, options={"excitation_frequency": f})
    assert ScheduleTablePolicy(TABLE, env).frequency(obs[None])[0] == pytest.approx(f, abs=2e-5)


def _vector(s):
    c, si = list(s.get("cos", [])) + [0.0, 0.0], list(s.get("sin", [])) + [0.0, 0.0]
    return np.array([s["mean"], c[0], si[0], c[1], si[1]])


def _obs_at(env, freqs):
    obs = np.zeros((len(freqs), env.observation_space.shape[0]), np.float32)
    lo, hi = env.cfg.frequency_band
    obs[:, env.batch.i_freq] = (2 * np.asarray(freqs) - hi - lo) / (hi - lo)
    return obs


def test_linear_interpolation_table_points_midpoints_and_ends(env):
    pol = ScheduleTablePolicy(TABLE, env, interpolation="linear")
    got = np.array([_schedule_of(env, a) for a in pol(_obs_at(env, [23.0, 23.25, 23.75, 21.0, 30.0]))])
    v = {f: _vector(s) for f, s in TABLE.items()}
    want = np.array([v[23.0], (v[23.0] + v[23.5]) / 2, (v[23.5] + v[24.0]) / 2, v[23.0], v[24.0]])
    np.testing.assert_allclose(got, want, rtol=1e-5, atol=0.05)  # N; the frequency is observed in float32


def test_nearest_takes_the_nearest_table_frequency(env):
    pol = ScheduleTablePolicy(TABLE, env)  # the default
    assert pol.interpolation == "nearest"
    got = pol(_obs_at(env, [23.0, 23.2, 23.3, 23.8, 21.0, 30.0]))
    want = [env.action_for_schedule(TABLE[f]["mean"], TABLE[f].get("cos", ()), TABLE[f].get("sin", ()))
            for f in (23.0, 23.0, 23.5, 24.0, 23.0, 24.0)]
    np.testing.assert_array_equal(got, want)  # the table's own actions, bit for bit
    one = ScheduleTablePolicy({23.5: TABLE[23.5]}, env)
    np.testing.assert_array_equal(one(_obs_at(env, [20.0, 23.5, 29.0])), [one.actions[0]] * 3)


def test_it_plays_in_the_vector_env_as_its_table_says():
    venv = DamperCycleVectorEnv(num_envs=2, max_episode_steps=None)
    obs, _ = venv.reset(seed=0, options={"excitation_frequency": 23.0})
    a = ScheduleTablePolicy(TABLE, venv)(obs)
    one = SemiActiveDamperCycleEnv()
    np.testing.assert_allclose(a, np.repeat(one.action_for_schedule(15000.0, [4000.0, 500.0], [-6000.0, 0.0])[None],
                                            2, 0), atol=2e-6)


@pytest.mark.parametrize("table,match", [
    ({}, "non-empty dict"),
    ({-1.0: {"mean": 1.0}}, "positive finite"),
    ({23.0: {"cos": [1.0]}}, "with 'mean'"),
    ({23.0: {"mean": 1.0, "phase": 0.0}}, "with 'mean'"),
    ({23.0: {"mean": 1.0, "cos": [1.0, 2.0, 3.0]}}, "harmonics beyond"),
])
def test_bad_tables_are_refused(env, table, match):
    with pytest.raises(ValueError, match=match):
        ScheduleTablePolicy(table, env)


def test_an_unknown_interpolation_is_refused(env):
    with pytest.raises(ValueError, match=r"interpolation='cubic' must be one of \['nearest', 'linear'\]"):
        ScheduleTablePolicy(TABLE, env, interpolation="cubic")


def test_the_evaluated_row_is_the_table_played_frequency_by_frequency():
    """At the table's own frequencies the controller plays each frequency's schedule: its
    response is that of ``evaluate_schedule_table`` (the optimal_periodic_schedule row's
    runner, one fixed action per frequency): bit for bit when it takes the nearest entry, and
    up to the float32 observation of the frequency when it interpolates."""
    from agents.evaluation import EvalSettings
    from agents.evaluation.models import evaluate_lookup_table, evaluate_schedule_table

    freqs, in_band = np.array([23.0, 23.5]), np.array([True, True])
    settings = EvalSettings.quick_settings()
    table = {f: TABLE[f] for f in freqs}
    want = evaluate_schedule_table(table, freqs, in_band, settings)
    lin = evaluate_lookup_table(TABLE, freqs, in_band, settings, source="test", interpolation="linear")
    np.testing.assert_allclose(lin.tip_amplitude, want.tip_amplitude, rtol=1e-6)
    np.testing.assert_allclose(lin.mean_radial_load, want.mean_radial_load, rtol=1e-6)
    got = evaluate_lookup_table(TABLE, freqs, in_band, settings, source="test")
    np.testing.assert_array_equal(got.tip_amplitude, want.tip_amplitude)
    np.testing.assert_array_equal(got.root_stress, want.root_stress)
    assert got.params["interpolation"] == "nearest"
    assert got.name == "optimal_schedule_table" and got.params["oracle"] is False
    assert got.params["fitted_frequencies_hz"] == [23.0, 23.5, 24.0] and not got.params["disjoint_from_grid"]
