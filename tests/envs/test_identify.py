"""``feedforward="identify_lookup"``: the per-cycle env plays the nominal table, identifies the
context from the first cycles, then plays its library's table for the estimate.

Oracles: the plain ``feedforward="lookup"`` env (the identifying one must play it bit for bit
until it has identified), the true context that the env was built with (the estimate must find
it at contexts that neither the estimator's training nor the evaluation grid holds), and the
library's own definition (its nearest table and the gain by homogeneity).
"""

from __future__ import annotations

import dataclasses

import gymnasium as gym
import numpy as np
import pytest

import damper_env  # noqa: F401  (registers the envs)
from damper_env import CYCLE_ENV_ID
from damper_env.envs import DamperCycleVectorEnv
from damper_env.envs.feedforward import (
    ESTIMATED_CONTEXT,
    ID_CYCLES,
    LIBRARIES,
    ContextIdentifyingTable,
    load_context_estimator,
    load_library,
)

#: contexts inside the envelope, off the evaluation grid and off the estimator's Sobol draws
HELD_OUT = [
    {"excitation_amplitude": 75.0, "friction_coefficient": 0.4, "contact_stiffness": 1.2e8},
    {"excitation_amplitude": 150.0, "friction_coefficient": 0.33, "contact_stiffness": 0.7e8},
    {"excitation_amplitude": 40.0, "friction_coefficient": 0.55, "contact_stiffness": 1.6e8},
]
FREQS = [22.93, 23.57, 24.28]


def _identify(ctx: dict, freqs) -> tuple[np.ndarray, np.ndarray]:
    """(each frequency's estimate (A, mu, k), its library table) after ID_CYCLES decisions."""
    venv = DamperCycleVectorEnv(num_envs=len(freqs), max_episode_steps=None, feedforward="identify_lookup",
                                contexts=ctx)
    venv.reset_many([0] * len(freqs), [{"excitation_frequency": f} for f in freqs])
    zero = np.zeros((len(freqs), venv.batch.n_agent))
    for _ in range(ID_CYCLES):
        *_, info = venv.step(zero)
    return info["context_estimate"], info["feedforward_table"]


@pytest.mark.parametrize("ctx", HELD_OUT, ids=["A75-mu0.40", "A150-mu0.33", "A40-mu0.55"])
def test_the_estimate_finds_the_true_context(ctx):
    """The env's own context is the oracle. The estimator's held-out RMS errors are about 1-2 % in
    the level and the stiffness and 0.006 in mu (its file's ``training``); here every estimate must
    be within 10 % and 0.04."""
    est, table = _identify(ctx, FREQS)
    true = np.array([ctx[k] for k in ESTIMATED_CONTEXT])
    np.testing.assert_allclose(est[:, 0], true[0], rtol=0.1)
    np.testing.assert_allclose(est[:, 1], true[1], atol=0.04)
    np.testing.assert_allclose(est[:, 2], true[2], rtol=0.1)
    assert np.all(table >= 0)


def test_it_plays_the_nominal_table_bit_for_bit_until_it_has_identified():
    """Until the estimate the env is feedforward="lookup" itself (observations and rewards equal);
    the estimate appears in info after decision ID_CYCLES, and the load schedule changes after it."""
    kw = dict(excitation_frequency=23.57, contexts=HELD_OUT[2])
    plain, ident = gym.make(CYCLE_ENV_ID, feedforward="lookup", **kw), gym.make(
        CYCLE_ENV_ID, feedforward="identify_lookup", **kw)
    o1, _ = plain.reset(seed=3)
    o2, i2 = ident.reset(seed=3)
    np.testing.assert_array_equal(o1, o2)
    assert i2["context_estimate"] is None and i2["feedforward_table"] == -1
    zero = np.zeros(plain.action_space.shape, np.float32)
    for d in range(1, ID_CYCLES + 1):
        o1, r1, *_, i1 = plain.step(zero)
        o2, r2, *_, i2 = ident.step(zero)
        np.testing.assert_array_equal(o1, o2)
        assert r1 == r2
        assert (i2["context_estimate"] is None) == (d < ID_CYCLES)
    *_, i1 = plain.step(zero)
    *_, i2 = ident.step(zero)
    assert i2["feedforward_table"] > 0  # mu 0.55 is not the nominal table's
    assert not np.array_equal(i1["load_command_history"], i2["load_command_history"])
    assert i2["load_command_history"].max() <= i2["feedforward_gain"] * ident.unwrapped.batch.sim.max_load * (1 + 1e-12)


def test_the_agent_action_is_ignored_while_it_probes():
    """During the ID_CYCLES probe decisions the agent's residual is not played (the estimator needs
    the nominal table's response); from the next decision on it is."""
    kw = dict(excitation_frequency=23.2, contexts=HELD_OUT[0], feedforward="identify_lookup")
    zero, busy = gym.make(CYCLE_ENV_ID, **kw), gym.make(CYCLE_ENV_ID, **kw)
    zero.reset(seed=2)
    busy.reset(seed=2)
    a = np.full(busy.action_space.shape, 0.3, np.float32)
    for _ in range(ID_CYCLES):
        o1, *_, i1 = zero.step(0 * a)
        o2, *_, i2 = busy.step(a)
        np.testing.assert_array_equal(o1, o2)
    assert i1["context_estimate"] == i2["context_estimate"]
    o1, *_ = zero.step(0 * a)
    o2, *_ = busy.step(a)
    assert not np.array_equal(o1, o2)


@pytest.mark.parametrize("name", sorted(LIBRARIES))
def test_the_library_choice_and_its_gain(name):
    """The nearest table in (mu, stiffness), scaled down to the estimated level; a table built below
    the level is not scaled up (the gain is at most 1)."""
    env = gym.make(CYCLE_ENV_ID, feedforward=name).unwrapped
    ff = env.batch.feedforward
    assert isinstance(ff, ContextIdentifyingTable)
    ctxs = ff.library_contexts
    for c in ctxs:  # half a table's level: that table, or one of the same mu and stiffness above the level
        half = (0.5 * c["excitation_amplitude"], c["friction_coefficient"], c["contact_stiffness"])
        j, g = ff.choose(half)
        assert (ctxs[j]["friction_coefficient"], ctxs[j]["contact_stiffness"]) == half[1:]
        assert ctxs[j]["excitation_amplitude"] >= half[0] and g == pytest.approx(half[0] / ctxs[j]["excitation_amplitude"])
    top = max(c["excitation_amplitude"] for c in ctxs)
    j, g = ff.choose((1.2 * top, ctxs[0]["friction_coefficient"], ctxs[0]["contact_stiffness"]))
    assert g == 1.0 and ctxs[j]["excitation_amplitude"] == top


def test_the_libraries_hold_the_tables_they_name():
    """Each library is the nominal table and its named files, each file searched at the context its
    name says (``agents.schedule_oracle.table_label``), every one a context of LIBRARY_CONTEXTS.
    Each larger library is the smaller one plus tables, in the same order (its first entries are
    played identically); a soft contact (k = 0.55e8 N/m) picks one of the soft tables, and a stiff
    one (1.9e8 N/m) one of the denser library's stiff tables."""
    from agents.schedule_oracle import LIBRARY_CONTEXTS, table_label

    assert {s for names in LIBRARIES.values() for s in names} == {table_label(c) for c in LIBRARY_CONTEXTS}
    for name, stems in LIBRARIES.items():
        lib = load_library(name)
        assert [table_label(c) for c, _ in lib] == list(stems)
    for small, large in (("identify_lookup", "identify_lookup_mu_k"), ("identify_lookup_mu_k", "identify_lookup_dense"),
                         ("identify_lookup_dense", "identify_lookup_low_mu")):
        assert LIBRARIES[large][: len(LIBRARIES[small])] == LIBRARIES[small]
    dense = gym.make(CYCLE_ENV_ID, feedforward="identify_lookup_dense").unwrapped.batch.feedforward
    for mu in (0.28, 0.45, 0.58):  # a stiff contact picks a stiff table of the denser library
        j, g = dense.choose((100.0, mu, 1.9e8))
        assert dense.library_contexts[j]["contact_stiffness"] == 2e8
        assert abs(dense.library_contexts[j]["friction_coefficient"] - mu) < 0.05 and g == pytest.approx(0.5)
    # a contact of mu 0.25-0.27 picks a mu 0.25 table of identify_lookup_low_mu at its stiffness, and
    # away from low mu the low-mu library chooses as the denser one does (its rule, a superset)
    low = gym.make(CYCLE_ENV_ID, feedforward="identify_lookup_low_mu").unwrapped.batch.feedforward
    for mu, k in ((0.25, 1e8), (0.26, 0.55e8), (0.27, 1.9e8), (0.22, 1.1e8)):
        j, g = low.choose((100.0, mu, k))
        assert low.library_contexts[j]["friction_coefficient"] == 0.25 and g == pytest.approx(0.5)
        assert low.library_contexts[j]["contact_stiffness"] == min((0.5e8, 1e8, 2e8), key=lambda t: abs(np.log(t / k)))
    for est in ((100.0, 0.45, 1.9e8), (60.0, 0.33, 1e8), (150.0, 0.55, 0.6e8), (121.0, 0.31, 1e8)):
        assert low.choose(est) == dense.choose(est)
    ff = gym.make(CYCLE_ENV_ID, feedforward="identify_lookup_mu_k").unwrapped.batch.feedforward
    for mu in (0.28, 0.45, 0.58):
        j, g = ff.choose((100.0, mu, 0.55e8))
        assert ff.library_contexts[j]["contact_stiffness"] == 0.5e8
        assert abs(ff.library_contexts[j]["friction_coefficient"] - mu) < 0.05 and g == pytest.approx(0.5)
    nominal = gym.make(CYCLE_ENV_ID, feedforward="identify_lookup").unwrapped.batch.feedforward
    assert all(c["contact_stiffness"] == 1e8 for c in nominal.library_contexts)
    # a hair above the nominal level: the larger library keeps the nominal table (scaling the
    # 200 N/m table down costs), the smaller one scales the 200 N/m table down (free there)
    # at 0.68e8 N/m the stiff table: a soft table on a stiffer contact weighs LIBRARY_STIFFER_FACTOR
    # (with LIBRARY_STIFFNESS_FACTOR both ways the soft one would be nearer, log 0.68 < log(0.5 / 0.68))
    j, _ = ff.choose((150.0, 0.3, 0.68e8))
    assert ff.library_contexts[j]["contact_stiffness"] == 1e8
    assert dataclasses.replace(ff, stiffer_factor=None).library_contexts[
        dataclasses.replace(ff, stiffer_factor=None).choose((150.0, 0.3, 0.68e8))[0]]["contact_stiffness"] == 0.5e8
    a_hair = (1.005 * nominal.library_contexts[0]["excitation_amplitude"], 0.3, 1e8)
    assert ff.choose(a_hair) == (0, 1.0)
    j, g = nominal.choose(a_hair)
    assert nominal.library_contexts[j]["excitation_amplitude"] == 200.0 and g == pytest.approx(a_hair[0] / 200.0)


@pytest.mark.parametrize("name", ["identify_lookup_dense", "identify_lookup_low_mu"])
def test_a_table_played_alone_is_the_library_where_it_is_chosen(name):
    """``benchmarks/library_choice.py`` scores choice rules offline, from each table played alone (a
    one-table library). That rests on two facts, checked here at a context off every grid: the
    estimate is made under the nominal table, so it is the same whichever table follows; and at a
    frequency where the library picks table j, its tip is that of table j alone, bit for bit."""
    from agents.evaluation import EvalSettings
    from agents.evaluation.rollouts import evaluate_cycle_policy
    from agents.policies import ConstantPolicy

    ctx, f = HELD_OUT[1], np.array(FREQS)
    ff = gym.make(CYCLE_ENV_ID, feedforward=name).unwrapped.batch.feedforward
    zero, band = ConstantPolicy(np.zeros(5)), np.ones(f.size, bool)
    full = evaluate_cycle_policy(zero, f, band, EvalSettings(), {"contexts": ctx, "feedforward": ff}).tip_amplitude
    venv = DamperCycleVectorEnv(num_envs=f.size, max_episode_steps=None, feedforward=ff, contexts=ctx)
    venv.reset_many([EvalSettings().seed] * f.size, [{"excitation_frequency": float(x)} for x in f])
    for _ in range(ID_CYCLES):
        *_, info = venv.step(np.zeros((f.size, 5)))
    picked = info["feedforward_table"]
    assert [ff.choose(e)[0] for e in info["context_estimate"]] == list(picked)
    for j in sorted(set(picked.tolist())):
        one = dataclasses.replace(ff, library_contexts=(ff.library_contexts[j],),
                                  library_tables=(ff.library_tables[j],))
        alone = evaluate_cycle_policy(zero, f, band, EvalSettings(), {"contexts": ctx, "feedforward": one}).tip_amplitude
        np.testing.assert_array_equal(np.asarray(alone)[picked == j], np.asarray(full)[picked == j])


def test_outside_the_band_it_stays_the_nominal_table():
    """Off the estimator's band nothing is identified: the nominal table plays on."""
    lo, hi = load_context_estimator().band
    venv = DamperCycleVectorEnv(num_envs=2, max_episode_steps=None, feedforward="identify_lookup")
    venv.reset_many([0, 0], [{"excitation_frequency": lo - 0.5}, {"excitation_frequency": hi + 1.0}])
    for _ in range(ID_CYCLES + 2):
        *_, info = venv.step(np.zeros((2, 5)))
    assert np.all(info["feedforward_table"] == -1) and np.all(np.isnan(info["context_estimate"]))
    np.testing.assert_array_equal(info["feedforward_gain"], 1.0)


def test_vector_env_is_the_single_env():
    """Sub-envs at different frequencies identify on their own: each is the single env, bit for bit."""
    ctx = HELD_OUT[0]
    venv = DamperCycleVectorEnv(num_envs=2, max_episode_steps=None, feedforward="identify_lookup", contexts=ctx)
    venv.reset_many([4, 4], [{"excitation_frequency": f} for f in FREQS[:2]])
    singles = [gym.make(CYCLE_ENV_ID, feedforward="identify_lookup", contexts=ctx, excitation_frequency=f,
                        max_episode_steps=None).unwrapped for f in FREQS[:2]]
    for s in singles:
        s.reset(seed=4)
    for _ in range(ID_CYCLES + 3):
        ov, rv, *_ = venv.step(np.zeros((2, 5)))
        for i, s in enumerate(singles):
            o, r, *_ = s.step(np.zeros(5, np.float32))
            np.testing.assert_array_equal(o, ov[i])
            assert r == rv[i]


@pytest.mark.parametrize("kw, match", [
    ({"harmonics": 3}, r"identify_lookup.*harmonics=2.*got harmonics=3"),
    ({"harmonics": 1}, r"harmonics beyond the env's: 2 terms, at most harmonics=1"),
    ({"level_normalized": True}, r"identify_lookup.*level_normalized=False.*level_normalized=True"),
])
def test_bad_configurations_are_refused(kw, match):
    with pytest.raises(ValueError, match=match):
        gym.make(CYCLE_ENV_ID, feedforward="identify_lookup", **kw)


def test_checkers_pass():
    """Smoke test: Gymnasium's checker with the identifying table across the envelope."""
    from gymnasium.utils.env_checker import check_env

    check_env(gym.make(CYCLE_ENV_ID, feedforward="identify_lookup", contexts="envelope").unwrapped,
              skip_render_check=True)


def test_residual_gain_scales_the_residual_by_the_table_gain():
    """With residual_gain=True the played residual is the table's gain g times the plain one (its
    loads scale with the level, as the table's do); both are read from the played action (the
    batch's ``prev``) against the zero residual's, after the probe."""
    ctx = {"excitation_amplitude": 60.0, "friction_coefficient": 0.4, "contact_stiffness": 1.2e8}
    kw = dict(excitation_frequency=23.5, contexts=ctx, feedforward="identify_lookup", residual_scale=0.03)
    envs = [gym.make(CYCLE_ENV_ID, residual_gain=flag, **kw).unwrapped for flag in (False, False, True)]
    for e in envs:
        e.reset(seed=3)
    zero = np.zeros(5, np.float32)
    for _ in range(ID_CYCLES):
        for e in envs:
            *_, info = e.step(zero)
    a = np.array([0.5, -0.4, 0.3, 0.2, -0.6], np.float32)
    for e, act in zip(envs, (zero, a, a)):
        *_, info = e.step(act)
    g = info["feedforward_gain"]
    assert 0.2 < g < 0.5  # 60 N/m on a table built at 200 N/m
    plain, scaled = envs[1].batch.prev[0] - envs[0].batch.prev[0], envs[2].batch.prev[0] - envs[0].batch.prev[0]
    np.testing.assert_allclose(plain, 0.03 * a.astype(float), rtol=1e-12)
    np.testing.assert_allclose(scaled, g * plain, rtol=1e-12)


@pytest.mark.parametrize("kw, match", [
    ({"feedforward": "lookup", "residual_gain": True}, r"residual_gain=True scales the residual by the gain.*'lookup'"),
    ({"feedforward": "identify_lookup", "residual_gain": "False"}, r"residual_gain='False' must be a bool"),
])
def test_bad_residual_gain_is_refused(kw, match):
    with pytest.raises((ValueError, TypeError), match=match):
        gym.make(CYCLE_ENV_ID, **kw)
