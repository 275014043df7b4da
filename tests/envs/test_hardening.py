"""Argument checks, observation bounds, build cost and the SB3 adapter's VecEnv contract
(issue 13, sections Env and SB3 adapter).

Oracles: the declared ``observation_space`` (``contains``); the load range a config can
produce, derived from its ``ScenarioParams``; the old build path of ``model.py`` (copied
below from git history) for the faster one; SB3's ``DummyVecEnv`` of single envs for the
adapter's infos, options and index semantics; stiffness-proportional damping, whose
modal damping ratio is exactly eta * omega / 2.
"""

from __future__ import annotations

import math
import sys
import time
import types

import gymnasium as gym
import numpy as np
import pytest
import scipy.linalg

import damper_env  # noqa: F401  (registers the env)
from damper_env import ENV_ID
from damper_env.envs import DamperVectorEnv, SB3VecEnv, SemiActiveDamperEnv
from damper_env.envs.semi_active import (
    FREQ_BOUND,
    MIN_CONTROL_PERIOD,
    frequency_range,
    load_range,
    make_config,
    max_excitation_amplitude,
)
from damper_env.physics import DivergenceError, blas, core
from damper_env.physics import model as model_mod
from damper_env.physics.params import GRAVITY, ScenarioParams, check_real

WARM = 0.05
T_MAX = 20


def make(**kw):
    kw.setdefault("warmup", WARM)
    return SemiActiveDamperEnv(**kw)


# ------------------------------------------------------------- 1. observation bounds
A_MAX = max_excitation_amplitude(ScenarioParams())
F_LO, F_HI = frequency_range(ScenarioParams().band)

ACCEPTED_EXTREMES = [
    {"damper_mass": 0.7, "actuation": "passive"},
    {"damper_mass": 1.0, "actuation": "passive"},
    {"damper_mass": 10.0, "actuation": "passive", "privileged": True},
    {"damper_mass": 10.0, "actuation": "semi-active"},
    {"damper_mass": 1e-3},
    {"excitation_frequency": F_HI},
    {"excitation_frequency": 0.5},
    {"excitation_amplitude": A_MAX, "excitation_frequency": 23.2},
    {"excitation_amplitude": A_MAX, "actuation": "passive", "excitation_frequency": 23.5, "damper_mass": 0.05},
    {"control_period": MIN_CONTROL_PERIOD},
    {"control_period": 0.02},
    {"physics": {"excitation": {"rotor_speed": 5.0}}, "actuation": "passive", "privileged": True},
    {"physics": {"excitation": {"gravity_angle": math.pi}}, "damper_mass": 0.6},
    {"physics": {"band": (100.0, 101.0)}, "excitation_frequency": 75.6},
]


@pytest.mark.parametrize("kwargs", ACCEPTED_EXTREMES, ids=lambda kw: ",".join(f"{k}={v}" for k, v in kw.items()))
def test_observations_stay_in_the_space_for_accepted_extreme_arguments(kwargs):
    env = make(**kwargs)
    space = env.observation_space
    rng = np.random.default_rng(0)
    for seed in (0, 1):
        obs, _ = env.reset(seed=seed)
        assert space.contains(obs), obs
        acts = [1.0, 1.0, -1.0, -1.0, *rng.uniform(-1, 1, 8), *np.tile([-1.0, 1.0], 10)]
        for a in acts:
            obs = env.step(np.array([a], np.float32))[0]
            assert space.contains(obs), (a, obs)


def test_load_observation_scales_by_the_load_range_of_the_config():
    # default scenario: unchanged, 2 P / max_load - 1
    env = make(damper_mass=0.3, actuation="passive")
    obs, info = env.reset(seed=0)
    max_load = env.cfg.scenario.actuator.max_load
    assert load_range(env.cfg.scenario) == (0.0, max_load)
    assert obs[4] == pytest.approx(2 * info["radial_load"] / max_load - 1, abs=1e-6)
    # a 10 kg damper's passive load is above max_load: it is the top of the range
    env = make(damper_mass=10.0, actuation="passive")
    sc = env.cfg.scenario
    passive = sc.centrifugal_load - 10.0 * GRAVITY
    assert passive > sc.actuator.max_load
    assert load_range(sc) == (0.0, pytest.approx(passive))
    obs, info = env.reset(seed=0)
    assert info["radial_load"] == pytest.approx(passive, rel=1e-9)
    assert obs[4] == pytest.approx(1.0, abs=1e-6)
    # without rotation gravity pulls the damper off the platforms: refused by name
    with pytest.raises(ValueError, match=r"passive radial load .*rotor_speed=0.0 rad/s.* must be > 0"):
        make(physics={"excitation": {"rotor_speed": 0.0}})


def test_frequency_range_is_derived_from_the_band_and_the_bound():
    lo, hi = ScenarioParams().band
    assert (F_LO, F_HI) == (0.0, pytest.approx(0.5 * (lo + hi) + FREQ_BOUND * 0.5 * (hi - lo)))
    for bad in (400.0, F_HI * 1.001):
        with pytest.raises(ValueError, match=r"excitation_frequency=.*allowed range \(0.0, 200.5\]"):
            make(excitation_frequency=bad)
        with pytest.raises(ValueError, match="excitation_frequency"):
            make().reset(seed=0, options={"excitation_frequency": bad})
    # a narrow band far from 0 also bounds from below
    lo2, hi2 = frequency_range((100.0, 101.0))
    assert lo2 == pytest.approx(75.5) and hi2 == pytest.approx(125.5)
    with pytest.raises(ValueError, match="excitation_frequency"):
        make(physics={"band": (100.0, 101.0)}, excitation_frequency=75.0)


# ------------------------------------------------------------------ 2. booleans
@pytest.mark.parametrize("bad", ["False", "True", "false", 0, 1, None, 1.0, [True]])
def test_privileged_must_be_a_real_bool(bad):
    with pytest.raises(TypeError, match=r"privileged=.* must be a bool"):
        make(privileged=bad)
    with pytest.raises(TypeError, match="privileged"):
        DamperVectorEnv(num_envs=1, privileged=bad, warmup=0.0)


def test_numpy_bools_are_accepted():
    assert make(privileged=np.bool_(True)).observation_space.shape == (14,)
    assert make(privileged=np.False_).cfg.privileged is False


def test_reseed_on_reset_must_be_a_real_bool():
    with pytest.raises(TypeError, match="reseed_on_reset"):
        SB3VecEnv(num_envs=1, seed=0, reseed_on_reset="no", warmup=0.0)


@pytest.mark.parametrize("bad", [True, np.True_, "0.5", b"1", 1 + 0j, np.complex128(0.5)])
def test_check_real_refuses_bools_strings_and_complex(bad):
    with pytest.raises(ValueError, match="damper_mass"):
        check_real("damper_mass", bad, 0.0, 10.0)
    with pytest.raises(ValueError, match="damper_mass"):
        make(damper_mass=bad)


# ------------------------------------------------------------ 3. control period
@pytest.mark.parametrize("bad", [1e-9, 1e-6, MIN_CONTROL_PERIOD * 0.99])
def test_control_period_has_a_lower_bound(bad):
    with pytest.raises(ValueError, match=r"control_period=.*allowed range \[5e-05, 0.02\]"):
        make(control_period=bad)


def test_shortest_control_period_resets_quickly_with_the_longest_warmup():
    env = make(control_period=MIN_CONTROL_PERIOD, warmup=2.0)
    t0 = time.perf_counter()
    env.reset(seed=0)
    assert time.perf_counter() - t0 < 30.0
    info = env.step(np.zeros(1))[4]
    assert info["time"] == pytest.approx(MIN_CONTROL_PERIOD)
    cfg = make_config(control_period=MIN_CONTROL_PERIOD, warmup=60.0)  # the bound of the warm-up count
    assert cfg.warmup / MIN_CONTROL_PERIOD <= 1_200_000


# ------------------------------------------------------------------ 4. n_elements
@pytest.mark.parametrize("bad", [1, 4, 7, 13, 66, 120])
def test_n_elements_must_be_a_multiple_of_6(bad):
    with pytest.raises(ValueError, match=r"n_elements=\d+ must be a multiple of 6 up to 60, one of \[6, 12, 18"):
        make_config(n_elements=bad)


def test_scenario_params_name_the_mesh_rule():
    with pytest.raises(ValueError, match=r"n_elements=4 .*platform.*multiple of 6"):
        ScenarioParams(n_elements=4)
    assert ScenarioParams().element_step() == 6


# ------------------------------------------------------------------ 5. build cost
def _old_fine_integrals(A, h):
    # the build path before the shared exponentials (git history of model.py)
    xg, wg = np.polynomial.legendre.leggauss(8)
    m = A.shape[0]
    j0 = np.zeros((m, m))
    j1 = np.zeros((m, m))
    for x, w in zip(xg, wg):
        t = 0.5 * (x + 1.0) * h
        E = scipy.linalg.expm(A * t)
        j0 += 0.5 * h * w * E
        j1 += 0.5 * h * w * t * E
    return scipy.linalg.expm(A * h), j0, j1


def _old_first_level(A, Q, tau, h, levels):
    rate = max(np.max(np.abs(np.linalg.eigvals(A))), 1.0 / tau, 1.0 / h)
    k = max(levels, int(math.ceil(math.log2(rate * h / 0.05))))
    s = h / 2**k
    phi, j0, j1 = _old_fine_integrals(A, s)
    _, je, _ = _old_fine_integrals(A - np.eye(A.shape[0]) / tau, s)
    xg, wg = np.polynomial.legendre.leggauss(8)
    xq = np.zeros_like(Q)
    for x, w in zip(xg, wg):
        E = scipy.linalg.expm(A * (0.5 * (x + 1.0) * s))
        xq += 0.5 * s * w * (E.T @ Q @ E)
    return k, s, phi, j0, j1, je, xq


def test_shared_exponentials_reproduce_the_old_build_to_round_off():
    sc = ScenarioParams()
    asm = model_mod.assemble(sc)
    M, K, C = asm.mass, asm.stiffness, asm.damping
    n = M.shape[0]
    nz = model_mod.Layout(n).nz
    rng = np.random.default_rng(0)
    A = np.zeros((nz, nz))
    A[:n, n : 2 * n] = np.eye(n)
    A[n : 2 * n, :n] = -np.linalg.solve(M, K)
    A[n : 2 * n, n : 2 * n] = -np.linalg.solve(M, C)
    A[n : 2 * n, 2 * n] = rng.normal(size=n)
    Q = np.zeros((nz, nz))
    Q[n : 2 * n, n : 2 * n] = C
    tau, h = sc.actuator.time_constant, 5e-4
    k, s, phi, j0, j1, je, xq = _old_first_level(A, Q, tau, h, 3)
    # the new finest level is the old one doubled k - 3 times; compare the finest (level k) by
    # asking for levels = k
    new = model_mod._level_matrices(A, Q, tau, h, k)[k]
    for name, old, got in zip(("phi", "J0", "J1", "Je", "Xq"), (phi, j0, j1, je, 0.5 * (xq + xq.T)), new):
        err = np.abs(got - old).max() / np.abs(old).max()
        assert err < 1e-13, (name, err)


def test_model_matrices_equal_the_old_build_path(monkeypatch):
    # the full build with the old _level_matrices (first level from the old path) against the new
    sc = ScenarioParams(damper=ScenarioParams().damper.__class__(mass=0.31))
    with blas.single_blas_thread():
        new = model_mod._build_matrices(sc, 5e-4)
    real = model_mod._level_matrices

    def old_levels(A, Q, tau, h, levels):
        k, s, phi, j0, j1, je, xq = _old_first_level(A, Q, tau, h, levels)
        out = {}
        for i in range(k, -1, -1):
            if i <= levels:
                out[i] = (phi, j0, j1, je, 0.5 * (xq + xq.T))
            if i == 0:
                break
            j1 = j1 + phi @ (j1 + s * j0)
            j0 = j0 + phi @ j0
            je = je + math.exp(-s / tau) * phi @ je
            xq = xq + phi.T @ xq @ phi
            phi = phi @ phi
            s = 2.0 * s
        return [out[i] for i in range(levels + 1)]

    monkeypatch.setattr(model_mod, "_level_matrices", old_levels)
    with blas.single_blas_thread():
        old = model_mod._build_matrices(sc, 5e-4)
    monkeypatch.setattr(model_mod, "_level_matrices", real)
    for name in ("phi", "work_rows", "dissipation_forms"):
        a, b = getattr(old, name), getattr(new, name)
        np.testing.assert_allclose(b, a, rtol=1e-12, atol=1e-13 * np.abs(a).max(), err_msg=name)


def test_build_restores_the_blas_thread_counts():
    ctl = blas.openblas_thread_controls()
    before = [get() for get, _ in ctl]
    model_mod.build_model(ScenarioParams(), 4e-4)
    with blas.single_blas_thread():
        assert all(get() == 1 for get, _ in ctl)
    assert [get() for get, _ in ctl] == before


def test_build_at_12_elements_is_seconds_not_minutes():
    t0 = time.perf_counter()
    model_mod.build_model(ScenarioParams(n_elements=12), 4.5e-4)  # a substep no other test caches
    assert time.perf_counter() - t0 < 15.0  # 0.4 s measured; 25 s before on a shared machine


# --------------------------------------------------------------------- 6. actions
def _stepped(action):
    env = make(warmup=0.0)
    env.reset(seed=0)
    return env.step(action)[0]


@pytest.mark.parametrize("good", [np.array([[0.3]]), np.array(0.3), 0.3, np.float32(0.3), [0.3], (0.3,),
                                  np.array([0.3], np.float32)])
def test_single_env_accepts_a_real_number_or_a_one_element_array(good):
    np.testing.assert_allclose(_stepped(good), _stepped(np.array([0.3], np.float32)), rtol=1e-6, atol=1e-7)


def test_single_env_accepts_integers():
    np.testing.assert_array_equal(_stepped(1), _stepped(np.array([1.0])))
    np.testing.assert_array_equal(_stepped(np.array([0], np.int64)), _stepped(0.0))


@pytest.mark.parametrize("bad", ["5", b"5", {"a": 1}, 1 + 0j, np.array([1 + 0j]), True, np.True_,
                                 np.array([True]), np.array(["5"]), ["5"], None, object()])
def test_single_env_refuses_non_real_actions(bad):
    env = make(warmup=0.0)
    env.reset(seed=0)
    with pytest.raises(TypeError, match=r"action=.*allowed: a finite real number"):
        env.step(bad)


@pytest.mark.parametrize("bad", [np.zeros(2), np.zeros((1, 2)), [0.1, 0.2], np.zeros(0), math.nan, np.array([np.inf])])
def test_single_env_refuses_wrong_sizes_and_non_finite(bad):
    env = make(warmup=0.0)
    env.reset(seed=0)
    with pytest.raises(ValueError, match=r"action=.*allowed: a finite real number"):
        env.step(bad)


@pytest.mark.parametrize("bad", [np.array([["5"], ["1"]]), np.array([1 + 0j, 0j]), np.array([True, False]),
                                 {"a": 1}, "00"])
def test_vector_env_refuses_non_real_actions(bad):
    venv = DamperVectorEnv(num_envs=2, warmup=0.0)
    venv.reset(seed=0)
    with pytest.raises(TypeError, match=r"(?s)action=.*allowed: a finite real int/float array of shape \(2, 1\)"):
        venv.step(bad)
    sb3 = SB3VecEnv(num_envs=2, seed=0, warmup=0.0)
    sb3.reset()
    with pytest.raises(TypeError, match="action"):
        sb3.step(bad)


def test_vector_env_wrong_size_names_the_action():
    venv = DamperVectorEnv(num_envs=3, warmup=0.0)
    venv.reset(seed=0)
    with pytest.raises(ValueError, match=r"action has shape \(2, 1\); allowed"):
        venv.step(np.zeros((2, 1)))


# --------------------------------------------------------------- 7. options, physics
@pytest.mark.parametrize("bad", ["x", 3, [("start", "rest")]])
def test_reset_options_must_be_a_dict_or_none(bad):
    env = make()
    with pytest.raises(TypeError, match=r"options=.* must be a dict or None"):
        env.reset(seed=0, options=bad)
    venv = DamperVectorEnv(num_envs=2, warmup=0.0)
    with pytest.raises(TypeError, match="options"):
        venv.reset(seed=0, options=bad)


@pytest.mark.parametrize("band", [22, "22-29", (22.0,), (22.0, 25.0, 29.0), (29.0, 22.0), (0.0, 29.0),
                                  ("22", "29"), (22.0, math.inf), {"lo": 22, "hi": 29}])
def test_band_must_be_a_pair_of_increasing_positive_floats(band):
    with pytest.raises(ValueError, match=r"band"):
        make(physics={"band": band})


@pytest.mark.parametrize("bad", ["1e-4", -1e-4, math.nan, 1.0, True])
def test_material_loss_is_validated(bad):
    with pytest.raises(ValueError, match=r"material_loss=.*\[0.0, 0.01\]"):
        make(physics={"material_loss": bad})


def test_physics_damper_mass_is_not_silently_overridden():
    with pytest.raises(TypeError, match=r"physics\['damper'\]\['mass'\].*damper_mass"):
        make(physics={"damper": {"mass": 0.4}})
    with pytest.raises(ValueError, match="excitation_amplitude.*both"):
        make(excitation_amplitude=100.0, physics={"excitation": {"amplitude": 50.0}})


# ------------------------------------------------------------------ 8. divergence
def test_excitation_amplitude_is_bounded_by_the_static_deflection_rule():
    sc = ScenarioParams()
    b = sc.beam
    assert A_MAX == pytest.approx(8 * b.youngs_modulus * b.second_moment / (250 * b.length**3))
    for bad in (3e4, 1e5, A_MAX * 1.01):
        with pytest.raises(ValueError, match=r"excitation_amplitude=.*allowed range \[0.0, 261"):
            make(excitation_amplitude=bad)
    with pytest.raises(ValueError, match="excitation_amplitude"):
        make(physics={"excitation": {"amplitude": 3e4}})
    # a stiffer blade accepts a larger load
    stiff = make_config(physics={"beam": {"youngs_modulus": 4.22e11}})
    assert max_excitation_amplitude(stiff.scenario) == pytest.approx(2 * A_MAX)


def test_largest_amplitude_with_the_damper_released_at_resonance_stays_physical():
    env = make(excitation_amplitude=A_MAX, excitation_frequency=23.2, start="rest", warmup=0.0)
    env.reset(seed=0)
    tip = 0.0
    for _ in range(2000):
        obs, *_, info = env.step(np.array([-1.0]))
        assert env.observation_space.contains(obs)
        tip = max(tip, np.abs(info["tip_dynamic"]).max())
    assert 0.02 * 1.2 < tip < 0.15 * 1.2  # a few % up to about 11 % of the blade length


def test_divergence_message_says_what_is_wrong_and_what_to_do():
    model = model_mod.build_model(ScenarioParams(), 5e-4)
    msg = str(core._divergence(model, " in env(s) [0]"))
    assert "control_period does not help" in msg
    assert "Lower excitation_amplitude" in msg and "120.0 N/m" in msg and "1.2 m" in msg
    # and it is what a run that leaves the linear range raises (amplitude forced past the check)
    env = make(excitation_frequency=23.2, start="rest", warmup=0.0)
    env.reset(seed=0)
    env.sim.exc[:, 1] *= 1e3  # 120 kN/m, far past the accepted range
    with pytest.raises(DivergenceError, match="Lower excitation_amplitude"):
        for _ in range(3000):
            env.step(np.array([-1.0]))


# --------------------------------------------------------------------- 13. damping
def test_material_damping_is_1p8_percent_at_the_23p2_hz_first_mode():
    sc = ScenarioParams()
    asm = model_mod.assemble(sc)
    M, K, C = asm.mass, asm.stiffness, asm.damping
    nb = 2 * sc.n_elements
    Mb, Kb, Cb = M[:nb, :nb], K[:nb, :nb], C[:nb, :nb]
    A = np.block([[np.zeros((nb, nb)), np.eye(nb)], [-np.linalg.solve(Mb, Kb), -np.linalg.solve(Mb, Cb)]])
    lam = np.linalg.eigvals(A)
    lam = lam[lam.imag > 0]
    first = lam[np.argmin(np.abs(lam))]
    wn = abs(first)
    zeta = -first.real / wn
    assert wn / (2 * np.pi) == pytest.approx(23.2, abs=0.05)
    assert zeta == pytest.approx(sc.material_loss * wn / 2, rel=1e-9)
    assert zeta == pytest.approx(0.018, abs=0.0005)


# ------------------------------------------------------------------- SB3 adapter
def _dummy(n, seed, **kw):
    from stable_baselines3.common.vec_env import DummyVecEnv

    kw.setdefault("warmup", WARM)
    env = DummyVecEnv([lambda: gym.make(ENV_ID, max_episode_steps=T_MAX, **kw)] * n)
    env.seed(seed)
    return env


def _assert_info_equal(a, b, path):
    assert set(a) == set(b), f"{path}: {sorted(set(a) ^ set(b))}"
    for k in a:
        if isinstance(a[k], dict):
            _assert_info_equal(a[k], b[k], f"{path}[{k!r}]")
        elif k == "terminal_observation":
            np.testing.assert_allclose(a[k], b[k], rtol=1e-6, atol=1e-6, err_msg=path)
        else:
            np.testing.assert_allclose(np.asarray(a[k], float), np.asarray(b[k], float), rtol=1e-7, atol=1e-12,
                                       err_msg=f"{path}[{k!r}]")


def test_step_and_reset_infos_equal_dummy_vec_env():
    n = 3
    ours = SB3VecEnv(num_envs=n, seed=5, warmup=WARM, max_episode_steps=T_MAX)
    ref = _dummy(n, 5)
    ours.reset(), ref.reset()
    for i in range(n):
        _assert_info_equal(ours.reset_infos[i], ref.reset_infos[i], f"reset_infos[{i}]")
    rng = np.random.default_rng(1)
    for k in range(T_MAX + 5):
        a = rng.uniform(-1, 1, (n, 1)).astype(np.float32)
        _, _, d1, inf1 = ours.step(a)
        _, _, d2, inf2 = ref.step(a)
        np.testing.assert_array_equal(d1, d2)
        for i in range(n):
            _assert_info_equal(inf1[i], inf2[i], f"step {k} env {i}")
            _assert_info_equal(ours.reset_infos[i], ref.reset_infos[i], f"step {k} reset_infos[{i}]")


def test_set_options_are_used_at_the_next_reset_only_like_dummy_vec_env():
    n = 3
    ours = SB3VecEnv(num_envs=n, seed=2, warmup=WARM, max_episode_steps=T_MAX)
    ref = _dummy(n, 2)
    for env in (ours, ref):
        env.set_options({"excitation_frequency": 25.0})
    o1, o2 = ours.reset(), ref.reset()
    np.testing.assert_allclose(o1, o2, rtol=1e-6, atol=1e-6)
    assert np.all(ours.venv.sim.frequency == 25.0)
    assert ours._options == [{}] * n
    o1, o2 = ours.reset(), ref.reset()  # options used once: drawn frequencies again
    np.testing.assert_allclose(o1, o2, rtol=1e-6, atol=1e-6)
    assert not np.any(ours.venv.sim.frequency == 25.0)
    per_env = [{"excitation_frequency": 24.0}, {}, {"excitation_frequency": 26.0, "start": "rest"}]
    for env in (ours, ref):
        env.set_options(per_env)
    np.testing.assert_allclose(ours.reset(), ref.reset(), rtol=1e-6, atol=1e-6)
    f = ours.venv.sim.frequency
    assert f[0] == 24.0 and f[1] != 24.0 and f[2] == 26.0


def test_bad_options_are_refused_by_name():
    env = SB3VecEnv(num_envs=2, seed=0, warmup=0.0)
    with pytest.raises(ValueError, match="options="):
        env.set_options([{}])
    with pytest.raises(TypeError, match=r"options\[1\]"):
        env.set_options([{}, "x"])
    with pytest.raises(TypeError, match="nope"):
        env.set_options({"nope": 1})


def test_per_env_max_episode_steps_through_set_attr():
    env = SB3VecEnv(num_envs=3, seed=0, warmup=0.0, max_episode_steps=10)
    env.set_attr("max_episode_steps", 7, indices=[0])
    assert env.get_attr("max_episode_steps") == [7, 10, 10]
    assert env.get_attr("max_episode_steps", indices=[2, 0]) == [10, 7]
    env.set_attr("max_episode_steps", None, indices=2)
    assert env.get_attr("max_episode_steps") == [7, 10, None]
    env.reset()
    done_at = {0: [], 1: [], 2: []}
    for k in range(1, 25):
        _, _, dones, infos = env.step(np.zeros((3, 1), np.float32))
        for i in range(3):
            if dones[i]:
                done_at[i].append(k)
                assert infos[i]["TimeLimit.truncated"] and "terminal_observation" in infos[i]
    assert done_at == {0: [7, 14, 21], 1: [10, 20], 2: []}
    with pytest.raises(ValueError, match="max_episode_steps"):
        env.set_attr("max_episode_steps", 0, indices=[1])


def test_shared_attributes_cannot_be_set_for_a_subset():
    env = SB3VecEnv(num_envs=3, seed=0, warmup=0.0)
    assert env.get_attr("frequency_band", indices=[1]) == [(22.0, 29.0)]
    with pytest.raises(ValueError, match=r"'frequency_band' belongs to the one DamperVectorEnv"):
        env.set_attr("frequency_band", (20.0, 30.0), indices=[0])
    env.set_attr("frequency_band", (20.0, 30.0))  # all envs: allowed
    assert env.get_attr("frequency_band") == [(20.0, 30.0)] * 3
    with pytest.raises(AttributeError):
        env.get_attr("no_such_attribute")
    with pytest.raises(IndexError, match="indices"):
        env.get_attr("frequency_band", indices=[3])


def test_env_method_calls_index_methods_once_per_index(monkeypatch):
    env = SB3VecEnv(num_envs=3, seed=0, warmup=0.0)
    env.reset()
    calls = []
    real = env.venv.reset_index
    monkeypatch.setattr(env.venv, "reset_index", lambda i, *a, **k: calls.append((i, a, k)) or real(i, *a, **k))
    env.env_method("reset_index", 1, indices=[0, 2])
    assert calls == [(0, (1,), {}), (2, (1,), {})]
    # the single env's reset(seed=..., options=...) per index, returning (obs, info)
    calls.clear()
    out = env.env_method("reset", seed=4, options={"excitation_frequency": 27.0}, indices=[1])
    assert calls == [(1, (), {"seed": 4, "options": {"excitation_frequency": 27.0}})]
    (obs, info), = out
    single = gym.make(ENV_ID, warmup=0.0)
    obs_ref, info_ref = single.reset(seed=4, options={"excitation_frequency": 27.0})
    np.testing.assert_allclose(obs, obs_ref, rtol=1e-6, atol=1e-6)
    assert set(info) == set(info_ref)
    # a shared method: all indices only
    with pytest.raises(ValueError, match="render_mode|belongs"):
        env.env_method("close", indices=[0])


def test_render_and_images_for_video_recording():
    env = SB3VecEnv(num_envs=2, seed=0, warmup=0.0, render_mode="rgb_array")
    assert env.render_mode == "rgb_array" and "rgb_array" in env.metadata["render_modes"]
    env.reset()
    imgs = env.get_images()
    assert len(imgs) == 2 and all(im.shape == (360, 480, 3) and im.dtype == np.uint8 for im in imgs)
    big = env.render()
    assert isinstance(big, np.ndarray) and big.shape == (720, 480, 3)  # tiled by SB3, 2 x 1
    assert env.env_method("render", indices=[1])[0].shape == (360, 480, 3)
    plain = SB3VecEnv(num_envs=2, seed=0, warmup=0.0)
    plain.reset()
    assert plain.render_mode is None
    with pytest.warns(UserWarning, match="render_mode"):
        assert plain.render() is None  # SB3's base class: no render_mode, no frame
    assert plain.get_images()[0].shape == (360, 480, 3)  # drawn in any mode


def test_vec_video_recorder_captures_frames(monkeypatch, tmp_path):
    from stable_baselines3.common.vec_env import VecVideoRecorder

    try:
        import moviepy  # noqa: F401

        have_moviepy = True
    except ImportError:  # not installed here: stand in for it; frames are captured, no file is written
        have_moviepy = False
        monkeypatch.setitem(sys.modules, "moviepy", types.ModuleType("moviepy"))
    env = SB3VecEnv(num_envs=2, seed=0, warmup=0.0, render_mode="rgb_array")
    rec = VecVideoRecorder(env, str(tmp_path), record_video_trigger=lambda step: step == 0, video_length=50)
    rec.reset()
    for _ in range(4):
        rec.step(np.zeros((2, 1), np.float32))
    assert rec.recording and len(rec.recorded_frames) == 5
    assert all(f.shape == (720, 480, 3) for f in rec.recorded_frames)
    if have_moviepy:
        rec.close()
        assert list(tmp_path.glob("*.mp4"))
    else:
        rec.recorded_frames = []
        rec.recording = False
