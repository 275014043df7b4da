"""The single Gymnasium env ``damper_env/SemiActiveDamper-v0``: API conformance, seeding,
argument validation, the action-to-load map, reward and info contracts, rendering.

Oracles: Gymnasium's and Stable-Baselines3's env checkers; the documented action map
``P = (a + 1) / 2 * max_load`` and ``a = 2 m Omega^2 R / max_load - 1``; the passive
load of a damper of mass m, ``m Omega^2 R - m g cos(gravity_angle)``; the documented
reward formula; the energy ledger identity input = material + friction + stored.
Resets use ``warmup=0.2`` (or less) to keep the suite short.
"""

from __future__ import annotations

import math
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env as gym_check_env

import damper_env
from damper_env import ENV_ID
from damper_env.envs import SemiActiveDamperEnv
from damper_env.envs.semi_active import TIP_REF
from damper_env.physics.params import GRAVITY

WARM = 0.2
OMEGA = 2 * math.pi * 50.0  # rotor speed, rad/s
RADIUS = 0.4  # damper radius, m


def make(**kw):
    kw.setdefault("warmup", WARM)
    return gym.make(ENV_ID, **kw)


def assert_tree_equal(a, b, path="info"):
    """Exact equality of nested dicts of floats / arrays."""
    if isinstance(a, dict):
        assert isinstance(b, dict) and set(a) == set(b), f"{path}: keys {sorted(a)} != {sorted(b)}"
        for k in a:
            assert_tree_equal(a[k], b[k], f"{path}[{k!r}]")
    else:
        np.testing.assert_array_equal(a, b, err_msg=path)


def rollout(env, seed, n, actions=None):
    obs, info = env.reset(seed=seed)
    env.action_space.seed(seed)
    out = [(obs, 0.0, False, False, info)]
    for k in range(n):
        a = env.action_space.sample() if actions is None else actions[k]
        out.append(env.step(a))
    return out


# --------------------------------------------------------------------------- checkers
@pytest.mark.parametrize(
    "kwargs",
    [
        {"actuation": "semi-active"},
        {"actuation": "passive"},
        {"actuation": "semi-active", "render_mode": "rgb_array"},
        {"actuation": "semi-active", "privileged": True, "effort_weight": 0.1},
    ],
    ids=["semi-active", "passive", "rgb_array", "privileged"],
)
def test_env_checkers_pass_without_warnings(kwargs):
    from stable_baselines3.common.env_checker import check_env as sb3_check_env

    env = make(**kwargs)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        gym_check_env(env.unwrapped, skip_render_check=False)
        sb3_check_env(env, warn=True, skip_render_check="render_mode" not in kwargs)
    env.close()


# ----------------------------------------------------------------------- registration
def test_registration_and_truncation_at_the_time_limit():
    """The time limit is ``damper_env.MAX_EPISODE_STEPS`` (1000 when these tests were
    specified, 2000 since), registered on the spec, used by the vector env's default and
    stated in the env's docstring; the episode truncates exactly there."""
    from damper_env.envs.vector import DEFAULT_MAX_EPISODE_STEPS

    t_max = damper_env.MAX_EPISODE_STEPS
    env = make()
    assert env.spec.id == ENV_ID
    assert env.spec.max_episode_steps == t_max
    assert DEFAULT_MAX_EPISODE_STEPS == t_max
    assert f"``max_episode_steps`` = {t_max} control periods" in " ".join(SemiActiveDamperEnv.__doc__.split())
    assert env.spec.vector_entry_point == "damper_env.envs.vector:DamperVectorEnv"
    assert isinstance(env.unwrapped, SemiActiveDamperEnv)
    env.reset(seed=0)
    a = np.zeros(1, np.float32)
    for k in range(1, t_max + 1):
        _, _, term, trunc, info = env.step(a)
        assert not term
        if k < t_max:
            assert not trunc, f"truncated early at step {k}"
    assert trunc
    assert info["time"] == pytest.approx(t_max * 1e-3, rel=1e-9)  # control periods of 1 ms
    env.close()


# ---------------------------------------------------------------------------- seeding
def test_same_seed_same_rollout_and_different_seeds_differ():
    env1, env2 = make(), make()
    r1 = rollout(env1, 123, 200)
    r2 = rollout(env2, 123, 200)
    for k, (s1, s2) in enumerate(zip(r1, r2)):
        np.testing.assert_array_equal(s1[0], s2[0], err_msg=f"obs at step {k}")
        assert s1[1] == s2[1] and s1[2:4] == s2[2:4]
        assert_tree_equal(s1[4], s2[4], f"info at step {k}")
    r3 = rollout(env1, 124, 5)
    lo, hi = env1.unwrapped.frequency_band
    f1, f3 = r1[0][4]["excitation_frequency"], r3[0][4]["excitation_frequency"]
    assert lo <= f1 <= hi and lo <= f3 <= hi
    assert f1 != f3
    assert not np.array_equal(r1[1][0], r3[1][0])


def test_frequencies_are_drawn_across_the_band():
    env = make(warmup=0.0)
    lo, hi = env.unwrapped.frequency_band
    assert (lo, hi) == (22.0, 29.0)
    env.reset(seed=5)
    f = np.array([env.reset()[1]["excitation_frequency"] for _ in range(200)])
    assert np.all((f >= lo) & (f <= hi))
    assert len(np.unique(f)) == 200
    # uniform on the band: mean within ~5 sigma of the centre, both halves populated
    assert abs(f.mean() - 25.5) < 5 * 7 / math.sqrt(12 * 200)
    assert 60 < np.sum(f < 25.5) < 140


def test_uniform_draws_follow_the_seeded_generator():
    # oracle: Gymnasium's seeding of np_random, then one uniform draw per reset
    from gymnasium.utils import seeding

    env = make(warmup=0.0)
    lo, hi = env.unwrapped.frequency_band
    rng, _ = seeding.np_random(11)
    for k in range(5):
        f = env.reset(seed=11 if k == 0 else None)[1]["excitation_frequency"]
        assert f == pytest.approx(rng.uniform(lo, hi), rel=1e-14)
        rng.uniform(0.0, 2 * np.pi)  # the phase draw


def test_resonance_window_brackets_the_first_pair_frequencies():
    # oracle: the pair's natural frequencies with the damper removed / stuck (an
    # eigenproblem of the assembled model) and the documented 0.5 Hz margin
    from damper_env.physics.model import pair_frequencies

    env = make(warmup=0.0, resonance_fraction=0.3)
    a, b = env.unwrapped.cfg.resonance_window
    pf = pair_frequencies(n_modes=1)
    assert a == pytest.approx(pf.free[0] - 0.5, abs=1e-12)
    assert b == pytest.approx(pf.stuck[0] + 0.5, abs=1e-12)
    assert 22.0 < a < 23.2 < 23.8 < b < 24.5
    assert make(warmup=0.0).unwrapped.cfg.resonance_window is None


@pytest.mark.parametrize("p", [0.0, 0.5, 1.0])
def test_resonance_fraction_gives_the_documented_mixture(p):
    # oracle: Kolmogorov-Smirnov test against the analytic mixture CDF
    # p U(window) + (1 - p) U(band); a wrong share or window fails at this sample size
    from scipy import stats

    env = make(warmup=0.0, resonance_fraction=p)
    lo, hi = env.unwrapped.frequency_band
    a, b = env.unwrapped.cfg.resonance_window or (lo, hi)
    env.reset(seed=2)
    f = np.array([env.reset()[1]["excitation_frequency"] for _ in range(400)])

    def cdf(x):
        return p * np.clip((x - a) / (b - a), 0, 1) + (1 - p) * np.clip((x - lo) / (hi - lo), 0, 1)

    assert stats.kstest(f, cdf).pvalue > 1e-3
    # and the sample rejects a clearly different share
    if p == 0.5:
        def cdf_wrong(x):
            return 0.2 * np.clip((x - a) / (b - a), 0, 1) + 0.8 * np.clip((x - lo) / (hi - lo), 0, 1)

        assert stats.kstest(f, cdf_wrong).pvalue < 1e-3


# ---------------------------------------------------------------------- reset options
def test_reset_option_fixes_frequency_for_one_episode():
    env = make()
    _, info = env.reset(seed=1, options={"excitation_frequency": 25.0})
    assert info["excitation_frequency"] == 25.0
    for _ in range(3):
        info = env.step(env.action_space.sample())[4]
        assert info["excitation_frequency"] == 25.0
    lo, hi = env.unwrapped.frequency_band
    f_next = env.reset()[1]["excitation_frequency"]
    assert lo <= f_next <= hi and f_next != 25.0


def test_reset_option_does_not_shift_the_rng_stream():
    # documented in _reset_options: the frequency is drawn even when fixed
    env1, env2 = make(warmup=0.0), make(warmup=0.0)
    env1.reset(seed=3, options={"excitation_frequency": 25.0})
    env2.reset(seed=3)
    assert env1.reset()[1]["excitation_frequency"] == env2.reset()[1]["excitation_frequency"]


def test_excitation_frequency_kwarg_fixes_it_always():
    env = make(excitation_frequency=26.5)
    for seed in (0, 1, None):
        assert env.reset(seed=seed)[1]["excitation_frequency"] == 26.5
    assert env.reset(options={"excitation_frequency": 24.0})[1]["excitation_frequency"] == 24.0
    assert env.reset()[1]["excitation_frequency"] == 26.5


def test_reset_option_start_rest():
    env = make(warmup=0.5)
    obs, info = env.reset(seed=0, options={"start": "rest"})
    # from the static rest state the dynamic tips and relative platform motion are zero
    np.testing.assert_allclose(obs[:4], 0.0, atol=1e-6)
    np.testing.assert_allclose(info["tip_dynamic"], 0.0, atol=1e-12)
    obs, _ = env.reset(seed=0)  # settled: the warmup leaves the pair vibrating
    assert np.abs(obs[2:4]).max() > 1e-3


def test_reset_options_bad_keys_and_values():
    env = make()
    with pytest.raises(TypeError, match="nope"):
        env.reset(seed=0, options={"nope": 1})
    with pytest.raises(TypeError, match="frequency"):
        env.reset(seed=0, options={"frequency": 25.0})
    for bad in (-1.0, 0.0, math.nan, math.inf, "fast", 2000.0):
        with pytest.raises(ValueError, match="excitation_frequency"):
            env.reset(seed=0, options={"excitation_frequency": bad})
    with pytest.raises(ValueError, match="start"):
        env.reset(seed=0, options={"start": "x"})


# ------------------------------------------------------------------------ bad kwargs
@pytest.mark.parametrize(
    "kwargs, name",
    [
        ({"damper_mass": -1}, "damper_mass"),
        ({"damper_mass": math.nan}, "damper_mass"),
        ({"damper_mass": 0}, "damper_mass"),
        ({"damper_mass": "heavy"}, "damper_mass"),
        ({"excitation_amplitude": -5}, "excitation_amplitude"),
        ({"excitation_frequency": 0}, "excitation_frequency"),
        ({"actuation": "active"}, "actuation"),
        ({"n_elements": 0}, "n_elements"),
        ({"n_elements": 2.5}, "n_elements"),
        ({"n_elements": True}, "n_elements"),
        ({"control_period": 0}, "control_period"),
        ({"control_period": 0.00075}, "control_period"),
        ({"control_period": 1.0}, "control_period"),
        ({"start": "x"}, "start"),
        ({"warmup": -1}, "warmup"),
        ({"effort_weight": -0.1}, "effort_weight"),
        ({"resonance_fraction": -0.1}, "resonance_fraction"),
        ({"resonance_fraction": 1.5}, "resonance_fraction"),
        ({"resonance_fraction": math.nan}, "resonance_fraction"),
        ({"physics": {"damper": {"friction_coefficient": -1}}}, "friction_coefficient"),
    ],
)
def test_invalid_kwargs_raise_value_error(kwargs, name):
    with pytest.raises(ValueError, match=name):
        make(**kwargs)


def test_invalid_render_mode_raises():
    # constructed directly: gymnasium.make warns about the unknown mode first
    with pytest.raises(ValueError, match="render_mode"):
        SemiActiveDamperEnv(render_mode="ansi", warmup=WARM)


@pytest.mark.parametrize(
    "kwargs, name",
    [
        ({"physics": {"nope": {}}}, "nope"),
        ({"physics": {"damper": {"nope": 1}}}, "nope"),
        ({"physics": {"damper": 0.3}}, "damper"),
        ({"physics": [1]}, "physics"),
        ({"foo": 1}, "foo"),
    ],
)
def test_unknown_kwargs_raise_type_error(kwargs, name):
    with pytest.raises(TypeError, match=name):
        make(**kwargs)


def test_valid_edge_kwargs_are_accepted():
    # a control period shorter than the substep, and a multiple of it
    for cp, n_sub in ((2.5e-4, 1), (5e-4, 1), (2e-3, 4)):
        env = make(control_period=cp, warmup=0.0)
        assert env.unwrapped.cfg.substeps == n_sub
        env.reset(seed=0)
        info = env.step(np.zeros(1, np.float32))[4]
        assert info["time"] == pytest.approx(cp, rel=1e-9)
    env = make(physics={"damper": {"friction_coefficient": 0.5}}, excitation_amplitude=0.0)
    assert env.unwrapped.model.scenario.damper.friction_coefficient == 0.5
    assert env.unwrapped.model.scenario.excitation.amplitude == 0.0


# --------------------------------------------------------------------------- actions
@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_non_finite_action_raises(bad):
    env = make()
    env.reset(seed=0)
    with pytest.raises(ValueError, match="action"):
        env.step(np.array([bad], np.float32))


def test_wrong_shape_action_raises():
    env = make()
    env.reset(seed=0)
    with pytest.raises(ValueError, match="action"):
        env.step(np.zeros(2, np.float32))


def test_obs_is_float32_and_in_space_under_extreme_actions():
    env = make()
    space = env.observation_space
    obs, _ = env.reset(seed=2)
    assert obs.dtype == np.float32 and space.contains(obs)
    rng = np.random.default_rng(0)
    # bang-bang, random and out-of-range (clipped) actions
    acts = np.concatenate([np.tile([-1.0, 1.0], 50), rng.uniform(-1, 1, 100), rng.uniform(-5, 5, 100)])
    for a in acts:
        obs = env.step(np.array([a], np.float32))[0]
        assert obs.dtype == np.float32 and obs.shape == (8,)
        assert space.contains(obs), obs


def test_out_of_range_action_is_clipped():
    env1, env2 = make(), make()
    r1 = rollout(env1, 4, 30, actions=[np.array([5.0], np.float32)] * 30)
    r2 = rollout(env2, 4, 30, actions=[np.array([1.0], np.float32)] * 30)
    for s1, s2 in zip(r1, r2):
        np.testing.assert_array_equal(s1[0], s2[0])
        assert s1[1] == s2[1]
    assert r1[-1][4]["actuator_command"] == pytest.approx(env1.unwrapped.sim.max_load, rel=1e-12)


def test_passive_mode_ignores_the_action():
    env1, env2 = make(actuation="passive"), make(actuation="passive")
    r1 = rollout(env1, 9, 100, actions=[np.array([-1.0], np.float32)] * 100)
    r2 = rollout(env2, 9, 100, actions=[np.array([1.0], np.float32)] * 100)
    for k, (s1, s2) in enumerate(zip(r1, r2)):
        np.testing.assert_array_equal(s1[0], s2[0], err_msg=f"obs at step {k}")
        assert s1[1] == s2[1]
        assert_tree_equal(s1[4], s2[4], f"info at step {k}")
    # the load is the damper's own centrifugal load less gravity (gravity_angle 0)
    m = 0.2
    assert r1[-1][4]["radial_load"] == pytest.approx(m * OMEGA**2 * RADIUS - m * GRAVITY, rel=1e-9)


# ------------------------------------------------------------- semi-active load map
@pytest.mark.parametrize("m", [0.1, 0.3, 0.5])
def test_constant_action_gives_the_documented_load(m):
    env = make()
    sim = env.unwrapped.sim
    a = np.array([2 * m * OMEGA**2 * RADIUS / sim.max_load - 1], np.float32)
    commanded = (float(a[0]) + 1) / 2 * sim.max_load
    assert commanded == pytest.approx(m * OMEGA**2 * RADIUS, rel=1e-6)
    env.reset(seed=0)
    for _ in range(20):  # 20 ms >> the 0.3 ms actuator lag
        obs, _, _, _, info = env.step(a)
    assert info["radial_load"] == pytest.approx(commanded, rel=1e-6)
    assert info["actuator_command"] == pytest.approx(commanded, rel=1e-9)
    assert obs[4] == pytest.approx(2 * commanded / sim.max_load - 1, abs=1e-6)
    # the normal forces balance the radial load (wedge statics: sum N ~ P / cos(alpha)
    # is not checked here, only that both faces carry load)
    assert np.all(info["normal_force"] > 0)


@pytest.mark.parametrize("m", [0.1, 0.3, 0.5])
def test_constant_action_reproduces_the_passive_design(m):
    """The semi-active env at the passive-equivalent action of mass m follows the
    passive env of mass m (same seed): its warmup is passive with its own mass and the
    actuator then adds nothing.

    Note: the docstring's formula ``a = 2 m Omega^2 R / max_load - 1`` neglects gravity;
    the exact passive load is ``m Omega^2 R - m g``, a 2.5e-4 relative difference.
    """
    passive = make(actuation="passive", damper_mass=m)
    semi = make(damper_mass=m)
    sim = semi.unwrapped.sim
    f_c = passive.unwrapped.sim.f_c
    assert f_c == pytest.approx(m * OMEGA**2 * RADIUS - m * GRAVITY, rel=1e-12)
    a_doc = 2 * m * OMEGA**2 * RADIUS / sim.max_load - 1
    a_exact = float(sim.action_for_total_load(f_c))
    assert abs(a_doc - a_exact) * sim.max_load / 2 == pytest.approx(m * GRAVITY, rel=1e-9)
    rp = rollout(passive, 11, 100, actions=[np.zeros(1)] * 100)
    rs = rollout(semi, 11, 100, actions=[np.array([a_exact])] * 100)
    for k, (sp, ss) in enumerate(zip(rp, rs)):
        np.testing.assert_allclose(ss[0], sp[0], rtol=1e-5, atol=1e-5, err_msg=f"obs at step {k}")
        assert ss[4]["radial_load"] == pytest.approx(sp[4]["radial_load"], rel=1e-9)
    assert rs[-1][1] == pytest.approx(rp[-1][1], rel=1e-5)


def test_full_release_gives_zero_load():
    env = make()
    env.reset(seed=0)
    for _ in range(20):
        obs, _, _, _, info = env.step(np.array([-1.0], np.float32))
    assert abs(info["radial_load"]) < 1e-6 * env.unwrapped.sim.max_load
    assert info["actuator_command"] == pytest.approx(0.0, abs=1e-9)
    np.testing.assert_array_equal(info["normal_force"], 0.0)  # the damper lifts off
    np.testing.assert_array_equal(info["friction_force"], 0.0)
    assert obs[4] == pytest.approx(-1.0, abs=1e-6)
    assert env.observation_space.contains(obs)


def test_actuator_lag_is_first_order_0p3_ms():
    # a step of command from the settled passive load: after one control period
    # (1 ms) the achieved load has covered 1 - exp(-1/0.3) of the step
    env = make(control_period=5e-4)
    sim = env.unwrapped.sim
    env.reset(seed=0)
    p0 = env.step(np.array([sim.action_for_total_load(sim.f_c)]))[4]["radial_load"]
    assert p0 == pytest.approx(sim.f_c, rel=1e-9)
    p1 = 15000.0
    p = env.step(np.array([sim.action_for_total_load(p1)]))[4]["radial_load"]
    tau = env.unwrapped.model.scenario.actuator.time_constant
    assert tau == pytest.approx(3e-4)
    assert (p - p0) / (p1 - p0) == pytest.approx(1 - math.exp(-5e-4 / tau), rel=1e-6)


# --------------------------------------------------------------------------- rewards
@pytest.mark.parametrize("w", [0.0, 0.5])
def test_reward_is_sum_of_terms(w):
    env = make(effort_weight=w)
    env.reset(seed=3)
    env.action_space.seed(3)
    prev = None
    for _k in range(100):
        a = env.action_space.sample()
        _, r, _, _, info = env.step(a)
        assert r == info["reward_vibration"] + info["reward_effort"]
        # vibration = -(A_L^2 + A_R^2) / 2 / (2 mm)^2, A^2 the squared instantaneous amplitude
        assert info["reward_vibration"] == pytest.approx(
            -0.5 * info["tip_amplitude_sq"].sum() / TIP_REF**2, rel=1e-12)
        assert info["reward_vibration"] < 0
        if prev is not None:
            assert info["reward_effort"] == pytest.approx(-w * (float(a[0]) - prev) ** 2, rel=1e-9, abs=1e-15)
        prev = float(a[0])
    assert type(r) is float


def test_squared_amplitude_against_mean_square_tip():
    """A^2 = x^2 + (xdot/omega)^2 >= x^2 pointwise, and for near-harmonic steady motion
    the mean of x^2 over whole cycles is A^2 / 2 (20 cycles at 25 Hz here)."""
    env = make(actuation="passive", excitation_frequency=25.0)
    env.reset(seed=0)
    ms, a2 = [], []
    for _ in range(1000):
        info = env.step(np.zeros(1, np.float32))[4]
        assert np.all(info["tip_amplitude_sq"] >= info["mean_square_tip"])
        ms.append(info["mean_square_tip"])
        a2.append(info["tip_amplitude_sq"])
    ratio = np.mean(ms[200:], axis=0) / np.mean(a2[200:], axis=0)
    np.testing.assert_allclose(ratio, 0.5, rtol=0.03)


def test_effort_is_zero_under_a_constant_action():
    env = make(effort_weight=0.5)
    sim = env.unwrapped.sim
    env.reset(seed=0)
    a = np.array([sim.action_for_total_load(sim.f_c)])  # the reset's implicit last action
    for _ in range(5):
        assert env.step(a)[4]["reward_effort"] == 0.0


def test_reset_info_rewards_are_zero():
    info = make(effort_weight=0.5).reset(seed=0)[1]
    assert info["reward_vibration"] == 0.0 and info["reward_effort"] == 0.0


# ------------------------------------------------------------------------------ info
def test_info_keys_shapes_and_clock():
    env = make()
    _, info0 = env.reset(seed=0)
    assert info0["time"] == 0.0
    for k in range(1, 11):
        info = env.step(env.action_space.sample())[4]
        assert info["time"] == pytest.approx(k * 1e-3, rel=1e-12)
    for key in ("time", "radial_load", "actuator_command", "excitation_frequency",
                "reward_vibration", "reward_effort"):
        assert isinstance(info[key], float), key
    for key in ("tip_displacement", "tip_dynamic", "normal_force", "friction_force", "mean_square_tip",
                "tip_amplitude_sq"):
        assert isinstance(info[key], np.ndarray) and info[key].shape == (2,), key
    e = info["energy"]
    assert set(e) == {"input", "friction", "material", "stored"}
    assert isinstance(e["input"], float) and isinstance(e["material"], float)
    assert isinstance(e["stored"], float)
    assert e["friction"].shape == (2,)
    assert np.all(e["friction"] >= 0) and e["material"] >= 0
    # |friction force| <= mu * normal force (Coulomb)
    mu = env.unwrapped.model.scenario.damper.friction_coefficient
    assert np.all(np.abs(info["friction_force"]) <= mu * info["normal_force"] * (1 + 1e-9) + 1e-9)
    # returned arrays are copies: mutating them does not touch the env
    info["tip_displacement"][:] = 123.0
    assert not np.any(env.step(env.action_space.sample())[4]["tip_displacement"] == 123.0)


def _ledger_residual(info):
    e = info["energy"]
    return (e["input"] - e["material"] - e["friction"].sum() - e["stored"]) / e["input"]


def test_energy_ledger_closes_under_constant_load():
    env = make()
    env.reset(seed=0)
    a = np.array([-0.33], np.float32)
    for _ in range(300):
        info = env.step(a)[4]
    assert info["energy"]["input"] > 1.0
    assert abs(_ledger_residual(info)) < 1e-3


def test_energy_ledger_closes_under_random_load():
    """Random actions jump the load every millisecond. The ledger residual then is
    ~2-3e-3 of the input after 300 steps at the default 0.5 ms substep (and shrinks
    about linearly with the substep); the 1e-3 bound holds only for smooth loads.
    Bound here at 1e-2: a loose but failing-capable check of the invariant."""
    env = make()
    env.reset(seed=0)
    env.action_space.seed(0)
    for _ in range(300):
        info = env.step(env.action_space.sample())[4]
    assert info["energy"]["input"] > 10.0
    assert abs(_ledger_residual(info)) < 1e-2


# ------------------------------------------------------------------------- rendering
def test_rgb_array_frames_change_with_state():
    env = make(render_mode="rgb_array")
    env.reset(seed=0)
    f0 = env.render()
    assert isinstance(f0, np.ndarray) and f0.dtype == np.uint8
    assert f0.ndim == 3 and f0.shape[2] == 3 and f0.shape[:2] == (360, 480)
    assert len(np.unique(f0.reshape(-1, 3), axis=0)) > 2  # not a blank frame
    for _ in range(20):
        env.step(np.array([0.8], np.float32))
    f1 = env.render()
    assert f1.shape == f0.shape
    assert np.abs(f1.astype(int) - f0.astype(int)).sum() > 0
    env.close()


def test_render_without_mode_warns_and_returns_none():
    env = make()
    env.reset(seed=0)
    with pytest.warns(UserWarning, match="render_mode"):
        assert env.unwrapped.render() is None


@pytest.mark.smoke
def test_human_render_runs_with_agg(monkeypatch):
    import matplotlib

    monkeypatch.setenv("MPLBACKEND", "Agg")
    matplotlib.use("Agg", force=True)
    env = make(render_mode="human")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # Agg is non-interactive: plt.pause may warn
        env.reset(seed=0)
        env.step(np.zeros(1, np.float32))
        assert env.render() is None
    env.close()
    assert env.unwrapped._renderer is None


def test_actuator_work_is_zero_for_passive_and_for_a_constant_load_over_whole_cycles():
    """Invariants of the actuator's work: none without an actuator; a constant force does
    no net work over whole cycles of periodic (steady) motion, while a modulated load can."""
    import damper_env  # noqa: F401

    env = gym.make("damper_env/SemiActiveDamper-v0", actuation="passive", excitation_frequency=25.0)
    env.reset(seed=0)
    for _ in range(50):
        _, _, _, _, info = env.step(np.array([0.7], np.float32))
    assert info["actuator_work"] == 0.0
    env = gym.make("damper_env/SemiActiveDamper-v0", excitation_frequency=25.0)
    env.reset(seed=0)
    a = np.array([env.unwrapped.sim.action_for_total_load(9000.0)], np.float32)
    for _ in range(1000):  # let the new constant load settle
        env.step(a)
    _, _, _, _, info = env.step(a)
    w0, e0 = info["actuator_work"], info["energy"]["input"]
    for _ in range(40 * 20):  # 20 cycles at 25 Hz
        _, _, _, _, info = env.step(a)
    assert abs(info["actuator_work"] - w0) < 1e-3 * (info["energy"]["input"] - e0)


@pytest.mark.parametrize("effort_weight", [0.0, 0.3])
@pytest.mark.parametrize("weighted", [False, True])
def test_one_envs_reward_floats_equal_the_batched_formula_bit_for_bit(effort_weight, weighted):
    """The single env computes its reward on floats (the fast path), the vector env on arrays:
    ``step_rewards`` must give the same bits both ways (reference: the array path)."""
    from damper_env.envs.sim import step_rewards

    rng = np.random.default_rng(7)
    n = 64
    amp_l, amp_r = rng.uniform(0, 4e-6, n) ** 2, rng.uniform(0, 4e-6, n) ** 2
    act, last = rng.uniform(-1, 1, n), rng.uniform(-1, 1, n)
    w = rng.uniform(0.3, 16.0, n) if weighted else None
    batch = step_rewards(amp_l, amp_r, act, last, effort_weight, w)
    for i in range(n):
        one = step_rewards(float(amp_l[i]), float(amp_r[i]), float(act[i]), float(last[i]), effort_weight,
                           None if w is None else float(w[i]))
        assert all(isinstance(v, float) for v in one)
        assert [v.hex() for v in one] == [float(b[i]).hex() for b in batch]


def test_step_info_arrays_are_the_steps_own():
    """The info's arrays are fresh per step: the next step leaves them as they were, and writing
    into one changes neither the env nor the other entries."""
    env = make()
    env.reset(seed=3)
    _, _, _, _, info = env.step(np.array([0.2], np.float32))
    kept = {k: np.array(info[k]) for k in ("tip_displacement", "normal_force", "mean_square_tip", "tip_amplitude_sq")}
    info["tip_displacement"][:] = np.nan
    info["mean_square_tip"][:] = np.nan
    assert np.all(np.isfinite(info["tip_dynamic"])) and np.all(np.isfinite(info["tip_amplitude_sq"]))
    _, _, _, _, nxt = env.step(np.array([-0.4], np.float32))
    np.testing.assert_array_equal(info["normal_force"], kept["normal_force"])
    np.testing.assert_array_equal(info["tip_amplitude_sq"], kept["tip_amplitude_sq"])
    assert np.all(np.isfinite(nxt["tip_displacement"])) and np.all(np.isfinite(nxt["mean_square_tip"]))
    assert not np.array_equal(nxt["tip_displacement"], kept["tip_displacement"])
