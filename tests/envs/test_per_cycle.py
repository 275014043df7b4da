"""The per-cycle env ``damper_env/SemiActiveDamperCycle-v0`` and its evaluation.

Oracles: Gymnasium's and SB3's env checkers; the 1 ms env and its evaluation
(``agents.evaluation``) on the same physics, passive and with the synchronous law; the
frequency-domain solution of the stuck, load-modulated, unexcited pair (as
``test_load_modulation_oracle.py``) for the reward and the harmonic features; the
documented phase lock, bounds, argument errors and info contract.
"""

from __future__ import annotations

import math
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env as gym_check_env

import damper_env
from agents.controllers import ConstantLoad, SynchronousModulation
from agents.cycle_eval import constant_policy, evaluate_cycle_policy
from agents.evaluation import EvalSettings, evaluate_controller, evaluate_passive
from damper_env import CYCLE_ENV_ID, ENV_ID
from damper_env.envs.per_cycle import CONTROL_PERIOD, SemiActiveDamperCycleEnv, root_stress
from damper_env.envs.semi_active import TIP_REF
from damper_env.physics.core import MEAS

WARM = 0.2


def make(**kw):
    kw.setdefault("warmup", WARM)
    return gym.make(CYCLE_ENV_ID, **kw)


def theta_of(env) -> float:
    """The sim's engine-order phase now, in [-pi, pi)."""
    m = env.unwrapped.sim.meas[0]
    return math.atan2(m[MEAS.phase_sin], m[MEAS.phase_cos])


# --------------------------------------------------------------------------- checkers
@pytest.mark.parametrize(
    "kwargs",
    [{}, {"actuation": "passive"}, {"harmonics": 1, "effort_weight": 0.1}, {"render_mode": "rgb_array"}],
    ids=["semi-active", "passive", "harmonics1", "rgb_array"],
)
def test_env_checkers_pass_without_warnings(kwargs):
    from stable_baselines3.common.env_checker import check_env as sb3_check_env

    env = make(**kwargs)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        gym_check_env(env.unwrapped, skip_render_check="render_mode" not in kwargs)
        sb3_check_env(env, warn=True, skip_render_check="render_mode" not in kwargs)
    env.close()


def test_registration_ids_and_truncation():
    assert damper_env.ENV_IDS == (ENV_ID, CYCLE_ENV_ID)
    t_max = damper_env.CYCLE_MAX_EPISODE_STEPS
    assert t_max == 48
    assert f"``max_episode_steps`` = {t_max} decisions" in " ".join(SemiActiveDamperCycleEnv.__doc__.split())
    env = make(excitation_frequency=24.0)
    assert env.spec.max_episode_steps == t_max
    env.reset(seed=0)
    a = env.unwrapped.passive_action()
    for k in range(1, t_max + 1):
        _, _, term, trunc, _ = env.step(a)
        assert not term and trunc == (k == t_max)


# -------------------------------------------------- same physics as the 1 ms env
FREQS = np.array([22.6, 23.5, 24.0, 26.0])


@pytest.fixture(scope="module")
def responses():
    s = EvalSettings()
    env = SemiActiveDamperCycleEnv()
    fc = env.sim.f_c
    n0, amp, phi = 1.2 * fc, 0.4 * fc, 1.0
    sync = SynchronousModulation(mean=n0, amplitude=amp, phase=phi)
    act = env.action_for_schedule(n0, [amp * math.cos(phi)], [-amp * math.sin(phi)])
    return {
        "passive_1ms": evaluate_passive(0.2, FREQS, None, s),
        "passive_cycle": evaluate_cycle_policy(None, FREQS, None, s, {"actuation": "passive"}),
        "constant_1ms": evaluate_controller(ConstantLoad(fc), FREQS, None, s),
        "constant_cycle": evaluate_cycle_policy(constant_policy(env.passive_action()), FREQS, None, s),
        "sync_1ms": evaluate_controller(sync, FREQS, None, s),
        "sync_cycle": evaluate_cycle_policy(constant_policy(act), FREQS, None, s),
    }


@pytest.mark.parametrize("pair, rtol", [("passive", 0.01), ("constant", 0.01), ("sync", 0.015)])
def test_cycle_evaluation_matches_the_1ms_evaluation(responses, pair, rtol):
    """Same physics, same 1 ms instants; the runs differ in the excitation phase at the start
    (drawn there, 0 here), so the transient after the switch from the passive load differs:
    measured 0.16 % (passive) and 0.8 % (synchronous law) at most."""
    a, b = responses[f"{pair}_1ms"], responses[f"{pair}_cycle"]
    np.testing.assert_allclose(b.tip_amplitude_lr, a.tip_amplitude_lr, rtol=rtol)
    np.testing.assert_allclose(b.root_stress, a.root_stress, rtol=rtol)
    # different windows (whole cycles here, 1 s there): per-cycle rates agree to a few %
    fa, fb = a.friction_energy_per_cycle.sum(1), b.friction_energy_per_cycle.sum(1)
    assert fa.max() > 0.01  # J per cycle: the damper slips somewhere on the grid
    np.testing.assert_allclose(fb, fa, rtol=0.03, atol=1e-3 * fa.max())


def test_passive_cycle_env_ignores_the_action_and_matches_a_constant_passive_load(responses):
    np.testing.assert_allclose(responses["passive_cycle"].tip_amplitude, responses["constant_cycle"].tip_amplitude,
                               rtol=0.01)
    out = []
    for a in (-1.0, 1.0):
        env = make(actuation="passive")
        env.reset(seed=1)
        for _ in range(3):
            _, r, *_, info = env.step(np.full(5, a, np.float32))
        out.append((r, info["tip_history"]))
        assert info["actuator_work"] == 0.0
    assert out[0][0] == out[1][0]
    np.testing.assert_array_equal(out[0][1], out[1][1])


# ------------------------------------------------------ frequency-domain oracle
MEAN, AMP, PHI = 20_000.0, 2_000.0, 0.3  # N, N, rad: both faces stay stuck
ORACLE_FREQS = (22.5, 23.8, 26.0)


def _tip_phasors(model, f):
    """Complex tip amplitudes (L, R), m, of the 1 ms zero-order-held command AMP cos(theta + PHI)
    through the actuator lag and the stuck pair: x = Re(X e^{i theta})."""
    return _phasors(model, f)[list(model.tip_dofs)]


def _phasors(model, f):
    """Complex amplitudes of every DOF of the stuck pair under that command (see ``_tip_phasors``)."""
    G, kc, cc = model.gap_matrix, model.contact_stiffness, model.contact_damping
    Ks = model.stiffness + G.T @ (kc[:, None] * G)
    Cs = model.damping + G.T @ (cc[:, None] * G)
    e = np.zeros(model.n_dof)
    e[model.radial_dof] = 1.0
    w = 2 * math.pi * f
    tau = model.scenario.actuator.time_constant
    h = 0.5 * w * CONTROL_PERIOD  # hold over one control period: delay dt/2, gain sinc
    hold = math.sin(h) / h * np.exp(-1j * h)
    return np.linalg.solve(Ks - w * w * model.mass + 1j * w * Cs, e) * AMP * np.exp(1j * PHI) * hold / (1 + 1j * w * tau)


@pytest.mark.parametrize("f", ORACLE_FREQS)
def test_reward_and_features_against_the_frequency_domain_solution(f):
    env = SemiActiveDamperCycleEnv(excitation_amplitude=0.0, excitation_frequency=f)
    env.reset(seed=0)
    a = env.action_for_schedule(MEAN, [AMP * math.cos(PHI)], [-AMP * math.sin(PHI)])
    rewards, obs_hist, stuck = [], [], True
    for k in range(int(4.5 * f)):  # about 4.5 s: the step of the mean load decays
        obs, r, *_ = env.step(a)
        if k >= int(4.5 * f) - 10:
            rewards.append(r)
            obs_hist.append(obs)
            stuck &= bool(np.all(env.sim.meas[0, MEAS.status] == 1.0))
    assert stuck
    X = _tip_phasors(env.model, f)
    exact = -(np.abs(X) ** 2).sum() / (2 * TIP_REF**2)
    assert np.mean(rewards) == pytest.approx(exact, rel=2e-3)  # measured: 1e-5
    # 1x features: x = a cos theta + b sin theta = Re(X e^{i theta}): a = Re X, b = -Im X
    o = np.mean(obs_hist, axis=0)
    expect = np.array([X[0].real, -X[0].imag, X[1].real, -X[1].imag]) / TIP_REF
    np.testing.assert_allclose(o[:4], expect, atol=2e-3 * np.abs(X).max() / TIP_REF)  # measured: 3e-5
    assert np.abs(o[4:8]).max() < 2e-3 * np.abs(X).max() / TIP_REF  # no 2x response of a linear system


# -------------------------------------------------------------------- phase lock
@pytest.mark.parametrize("f", [22.3, 25.0, 28.7])
def test_decisions_stay_locked_to_the_engine_order_phase(f):
    env = make(excitation_frequency=f)
    env.reset(seed=2)
    step_phase = 2 * math.pi * f * CONTROL_PERIOD
    assert -1e-9 < theta_of(env) < step_phase  # theta = 0 at t = 0, to rounding
    per = 1.0 / (f * CONTROL_PERIOD)
    total = int(round(env.unwrapped.sim.meas[0, MEAS.time] / CONTROL_PERIOD))
    rng = np.random.default_rng(0)
    for j in range(1, 49):
        _, _, _, _, info = env.step(rng.uniform(-1, 1, 5).astype(np.float32))
        th = theta_of(env)
        assert -1e-7 < th < step_phase + 1e-9, f"decision {j} ends at theta={th:.4f}"
        n = info["cycle_steps"]
        assert n in (math.floor(per), math.ceil(per))
        total += n
        # no drift: the decisions so far span j + 1 cycles (the reset's one included) to within one step
        assert abs(total - (j + 1) * per) < 1.0 + 1e-9
        assert info["time"] == pytest.approx(total * CONTROL_PERIOD, abs=1e-9)


# --------------------------------------------------------------- bounds and errors
@pytest.mark.parametrize(
    "kwargs",
    [{"excitation_amplitude": 2000.0}, {"damper_mass": 0.01}, {"damper_mass": 10.0}, {"harmonics": 3},
     {"excitation_frequency": 200.0, "harmonics": 1}, {"excitation_frequency": 1.0, "warmup": 0.0}],
    ids=["strong", "massless", "heavy", "h3", "200Hz", "1Hz"],
)
def test_observations_stay_in_the_declared_space_under_extreme_actions(kwargs):
    env = make(**kwargs)
    space = env.observation_space
    h = kwargs.get("harmonics", 2)
    assert space.shape == (13 + 2 * h,) and env.action_space.shape == (1 + 2 * h,)
    obs, _ = env.reset(seed=0)
    assert space.contains(obs)
    n = env.action_space.shape[0]
    actions = [np.full(n, -1.0), np.full(n, 1.0), np.r_[1.0, np.full(n - 1, -1.0)], np.full(n, 7.0)]
    for k in range(6 if kwargs.get("excitation_frequency") != 1.0 else 2):
        obs, r, *_ = env.step(np.asarray(actions[k % len(actions)], np.float32))
        assert space.contains(obs), (k, obs)
        assert np.isfinite(r)


@pytest.mark.parametrize(
    "kwargs, match",
    [({"harmonics": 0}, "harmonics=0"), ({"harmonics": 2.0}, "harmonics"), ({"harmonics": True}, "harmonics"),
     ({"effort_weight": -1.0}, "effort_weight"), ({"excitation_frequency": 0.5}, "excitation_frequency"),
     ({"actuation": "active"}, "actuation"), ({"damper_mass": -0.1}, "damper_mass"),
     ({"render_mode": "ascii"}, "render_mode"), ({"warmup": -1.0}, "warmup")],
)
def test_bad_arguments_raise_naming_the_argument(kwargs, match):
    with pytest.raises(ValueError, match=match):
        SemiActiveDamperCycleEnv(**kwargs)


def test_bad_actions_options_and_unknown_arguments_raise():
    with pytest.raises(TypeError, match="control_period"):
        SemiActiveDamperCycleEnv(control_period=1e-3)
    env = make()
    with pytest.raises(ValueError, match="excitation_frequency"):
        env.reset(options={"excitation_frequency": 0.5})
    env.reset(seed=0)
    with pytest.raises(ValueError, match="action"):
        env.step(np.array([0.0, np.nan, 0, 0, 0]))
    with pytest.raises(ValueError, match="shape"):
        env.step(np.zeros(3))
    with pytest.raises(TypeError, match="action"):
        env.step("up")


# ------------------------------------------------------------------- info contract
def test_info_histories_shapes_and_units():
    env = make(excitation_frequency=23.5)
    env.reset(seed=0)
    _, r, _, _, info = env.step(env.unwrapped.passive_action())
    n = info["cycle_steps"]
    assert n in (42, 43)  # 1 / (23.5 Hz * 1 ms) = 42.6
    for key, shape in [("tip_history", (n, 2)), ("time_history", (n,)), ("root_stress_history", (n, 2)),
                       ("radial_load_history", (n,)), ("load_command_history", (n,)),
                       ("friction_force_history", (n, 2))]:
        assert info[key].shape == shape, key
    np.testing.assert_array_equal(info["tip_history"][-1], info["tip_displacement"])
    assert info["time_history"][-1] == info["time"]
    np.testing.assert_allclose(np.diff(info["time_history"]), CONTROL_PERIOD, rtol=1e-9)
    # metres: the passive response near resonance is a few mm
    amp = 0.5 * np.ptp(info["tip_history"], axis=0)
    assert np.all((amp > 0.5e-3) & (amp < 10e-3))
    sim = env.unwrapped.sim
    np.testing.assert_allclose(info["root_stress_history"][-1], root_stress(sim.states, sim.model.scenario)[0])
    assert info["radial_load_history"][-1] == info["radial_load"]
    for k in ("time", "tip_displacement", "actuator_work", "energy", "normal_force", "friction_force"):
        assert k in info
    # the reward is the mean square of the alternating tips: close to the plain sample variance
    var = np.var(info["tip_history"], axis=0).sum() / TIP_REF**2
    assert r == pytest.approx(-var, rel=0.05)
    assert info["reward_vibration"] == r and info["reward_effort"] == 0.0


def test_effort_term_is_the_squared_change_of_action():
    env = make(effort_weight=0.5)
    env.reset(seed=0)
    a0 = env.unwrapped.passive_action()
    a1 = np.array([0.1, 0.2, -0.3, 0.0, 0.4], np.float32)
    _, r, *_, info = env.step(a1)
    assert info["reward_effort"] == pytest.approx(-0.5 * np.sum((a1.astype(float) - a0) ** 2))
    assert r == pytest.approx(info["reward_vibration"] + info["reward_effort"])


# ------------------------------------------------------------------------ seeding
def _rollout(env, seed, n):
    obs, info = env.reset(seed=seed)
    env.action_space.seed(seed)
    out = [(obs, 0.0, info)]
    for _ in range(n):
        o, r, _, _, info = env.step(env.action_space.sample())
        out.append((o, r, info))
    return out


def test_same_seed_same_rollout_and_the_1ms_env_frequency_draw():
    r1, r2 = _rollout(make(), 7, 4), _rollout(make(), 7, 4)
    for (o1, x1, i1), (o2, x2, i2) in zip(r1, r2):
        np.testing.assert_array_equal(o1, o2)
        assert x1 == x2
        np.testing.assert_array_equal(i1["tip_history"], i2["tip_history"])
    one_ms = gym.make(ENV_ID, warmup=0.0)
    cyc = make(warmup=0.0)
    for seed in (0, 1, 2):
        f1 = one_ms.reset(seed=seed)[1]["excitation_frequency"]
        assert cyc.reset(seed=seed)[1]["excitation_frequency"] == f1
    cyc = make(warmup=0.0, resonance_fraction=0.5)
    one_ms = gym.make(ENV_ID, warmup=0.0, resonance_fraction=0.5)
    assert cyc.reset(seed=4)[1]["excitation_frequency"] == one_ms.reset(seed=4)[1]["excitation_frequency"]
    assert cyc.reset(seed=4, options={"excitation_frequency": 27.0})[1]["excitation_frequency"] == 27.0


@pytest.mark.smoke
def test_render_rgb_array():
    env = make(render_mode="rgb_array")
    env.reset(seed=0)
    env.step(env.unwrapped.passive_action())
    frame = env.render()
    assert frame.dtype == np.uint8 and frame.ndim == 3


# ------------------------------------------------------------- root-stress term
def test_stress_term_against_the_frequency_domain_solution():
    """``stress_weight``: the stuck, load-modulated pair of the oracle above; the stress term
    must be -w (|S_L|^2 + |S_R|^2) / (2 STRESS_REF^2) with S the root stress phasors
    ``root_stress_coefficients . (W1, PSI1)`` of the frequency-domain solution; the
    vibration term is unchanged by the weight."""
    from damper_env.envs.per_cycle import STRESS_REF, root_stress_coefficients

    f, w_s = 23.8, 0.7
    env = SemiActiveDamperCycleEnv(excitation_amplitude=0.0, excitation_frequency=f, stress_weight=w_s)
    ref = SemiActiveDamperCycleEnv(excitation_amplitude=0.0, excitation_frequency=f)
    env.reset(seed=0)
    ref.reset(seed=0)
    a = env.action_for_schedule(MEAN, [AMP * math.cos(PHI)], [-AMP * math.sin(PHI)])
    terms = []
    n = int(4.5 * f)
    for k in range(n):
        _, r, *_, info = env.step(a)
        _, r0, *_, info0 = ref.step(a)
        assert info["reward_vibration"] == info0["reward_vibration"]
        assert r == pytest.approx(info["reward_vibration"] + info["reward_stress"], rel=1e-12)
        if k >= n - 10:
            terms.append(info["reward_stress"])
    m = env.model
    X = _phasors(m, f)
    c = root_stress_coefficients(m.scenario)
    ne = m.scenario.n_elements
    S = np.array([c @ X[0:2], c @ X[2 * ne:2 * ne + 2]])
    exact = -w_s * (np.abs(S) ** 2).sum() / (2 * STRESS_REF**2)
    assert exact < -1e-5  # (a 2 kN modulation: small, but far from the float noise)
    assert np.mean(terms) == pytest.approx(exact, rel=5e-3)


def test_stress_weight_zero_is_the_default_reward_and_bad_weight_raises():
    with pytest.raises(ValueError, match="stress_weight"):
        SemiActiveDamperCycleEnv(stress_weight=-0.1)
    env = make()
    env.reset(seed=0)
    _, r, *_, info = env.step(env.unwrapped.passive_action())
    assert info["reward_stress"] == 0.0
    assert r == info["reward_vibration"] + info["reward_effort"]
    assert info["mean_square_root_stress"].shape == (2,) and np.all(info["mean_square_root_stress"] > 0)


#: info keys the compiled features compute (summed in another order than numpy's): equal to
#: the reference at rounding level; every other key comes from the physics alone
_FEATURE_KEYS = ("mean_square_tip", "mean_square_root_stress", "reward_vibration", "reward_stress", "reward_effort")


@pytest.mark.parametrize("kwargs", [{}, {"actuation": "passive"}, {"actuation": "dissipative"}, {"harmonics": 3},
                                    {"contexts": "envelope"}, {"level_normalized": True}, {"effort_weight": 0.3},
                                    {"actuation": "brake"}])
def test_compiled_cycle_equals_the_step_by_step_reference(kwargs, monkeypatch):
    """The fast path (``CycleBatch.play``: one compiled call for the physics of a decision and
    one for its features) against the slow reference (``CycleBatch.play_reference``:
    ``DamperSim.step`` once per 1 ms and the features in numpy, the env before issue 20):
    over random decisions, the physics (histories, forces, energies) bit for bit and the
    features, mean squares, rewards and observations within 1e-12 relative (the compiled sums
    run in sample order). With ``level_normalized`` the next loads scale with the measured
    level, so the physics too may move at rounding level there (1e-10 relative)."""
    from damper_env.envs.cycle_batch import CycleBatch

    def rollout(play):
        monkeypatch.setattr(CycleBatch, "play", play)
        env = SemiActiveDamperCycleEnv(**kwargs)
        obs, info = env.reset(seed=11)
        rng = np.random.default_rng(5)
        out = [(obs, 0.0, info)]
        for _ in range(8):
            obs, r, _, _, info = env.step(rng.uniform(-1.0, 1.0, env.action_space.shape))
            out.append((obs, r, info))
        return out

    fast = rollout(CycleBatch.play)
    slow = rollout(CycleBatch.play_reference)
    exact_physics = not kwargs.get("level_normalized")
    # level_normalized: the loads follow a level computed in two summation orders, and the
    # difference grows through the stick-slip steps (3.6e-12 of the material dissipation on an
    # AMD EPYC, within 1e-12 on the Intel Xeon that recorded the goldens); still rounding level
    tol = 1e-12 if exact_physics else 1e-10

    def same(a, b, key):
        a, b = np.asarray(a, float), np.asarray(b, float)
        if exact_physics and key not in _FEATURE_KEYS:
            np.testing.assert_array_equal(a, b, err_msg=f"info[{key!r}]")
        else:
            scale = max(float(np.max(np.abs(b))), 1e-300)
            assert float(np.max(np.abs(a - b))) <= tol * scale, f"info[{key!r}]"

    for (o1, r1, i1), (o2, r2, i2) in zip(fast, slow):
        np.testing.assert_allclose(o1, o2, rtol=1e-6, atol=1e-6 * float(np.max(np.abs(o2))))
        assert r1 == pytest.approx(r2, rel=tol, abs=1e-300)
        assert i1.keys() == i2.keys()
        for k in i1:
            if isinstance(i1[k], dict):
                for kk in i1[k]:
                    same(i1[k][kk], i2[k][kk], f"{k}.{kk}")
            else:
                same(i1[k], i2[k], k)


def test_settled_start_cache_gives_the_marched_state():
    """The settled start is marched once per process and then copied: an env reset after the
    cache is cleared and one reset from the cache start from the same state, bit for bit."""
    from damper_env.envs import sim as sim_mod

    def start():
        env = SemiActiveDamperCycleEnv()
        env.reset(seed=2, options={"excitation_frequency": 23.45})
        return env.sim.states.copy(), env.sim.tip_mean.copy()

    sim_mod._SETTLED.clear()
    marched = start()
    assert len(sim_mod._SETTLED) == 1
    cached = start()
    np.testing.assert_array_equal(marched[0], cached[0])
    np.testing.assert_array_equal(marched[1], cached[1])
    assert len(sim_mod._SETTLED) == 1


def test_settled_start_cache_does_not_keep_a_model_alive():
    """The cache of settled starts holds its model weakly: once nothing else refers to a model
    (a context's step matrices, 3.6 MB at 6 elements), it is freed. Before, every new context of
    a training run stayed in memory, up to the cache's 4096 entries."""
    import gc
    import weakref

    from damper_env.envs import sim as sim_mod
    from damper_env.physics import state
    from damper_env.physics.model import _build_matrices
    from damper_env.physics.params import ScenarioParams

    model = _build_matrices(ScenarioParams(), 5e-4)  # not through build_model's cache
    exc = state.excitation_array(23.45, 120.0, 0.0, 0.0, 1)[0]
    sim_mod._settled_start(model, state.initial_state(model, 0.0, 1)[0], exc, 20, np.zeros(2), 0.01)
    ref = weakref.ref(model)
    del model
    gc.collect()
    assert ref() is None
