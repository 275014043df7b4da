"""Contexts (issue 18): draws, pinning, info, observation, bad input, checkers, the vector env,
and two physics oracles: degree-1 homogeneity in (excitation, load), and the passive optimum's
load proportional to the excitation level."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest

import damper_env
from damper_env.envs import contexts as ctxmod
from damper_env.envs.contexts import CONTEXT_NAMES, ENVELOPE
from damper_env.physics import model as model_mod
from damper_env.physics.params import ScenarioParams

ENV_IDS = (damper_env.ENV_ID, damper_env.CYCLE_ENV_ID)
NOMINAL = {"excitation_amplitude": 120.0, "friction_coefficient": 0.3, "contact_stiffness": 1.0e8,
           "rotor_speed": 2.0 * math.pi * 50.0}


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_none_reports_the_nominal_context_and_draws_nothing(env_id):
    a, b = gym.make(env_id), gym.make(env_id, contexts="envelope")
    _, ia = a.reset(seed=11)
    _, ib = b.reset(seed=11)
    assert ia["context"] == NOMINAL
    # the frequency comes first from the same stream, so a seed draws the same frequency
    assert ia["excitation_frequency"] == ib["excitation_frequency"]
    assert ib["context"] != NOMINAL


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_draws_are_seeded_inside_the_ranges_and_log_uniform(env_id):
    env = gym.make(env_id, contexts="envelope")
    draws = [env.reset(seed=s)[1]["context"] for s in range(40)]
    again = [env.reset(seed=s)[1]["context"] for s in range(3)]
    assert again == draws[:3]
    for name, (lo, hi) in ENVELOPE.items():
        vals = np.array([d[name] for d in draws])
        assert np.all((vals >= lo) & (vals <= hi)), name
        assert len(set(vals.tolist())) == vals.size, name
    for d in draws:
        assert set(d) == set(CONTEXT_NAMES) and all(isinstance(v, float) for v in d.values())
        assert d["rotor_speed"] == NOMINAL["rotor_speed"]  # not in the envelope: nominal


def test_log_uniform_and_uniform_draw_laws():
    """The excitation (log-uniform) has its median at the geometric mean, mu (uniform) at the
    arithmetic mean (4000 draws: the median's standard error is about 1 % of the range)."""
    spec = ctxmod.make_contexts("envelope", damper_env.envs.config.make_config().scenario)
    rng = np.random.default_rng(0)
    d = [spec.draw(rng) for _ in range(4000)]
    exc = np.median([c["excitation_amplitude"] for c in d])
    mu = np.median([c["friction_coefficient"] for c in d])
    assert exc == pytest.approx(math.sqrt(30.0 * 200.0), rel=0.05)
    assert mu == pytest.approx(0.425, abs=0.01)


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_pinned_options_fixed_values_and_full_info(env_id):
    env = gym.make(env_id, contexts={"friction_coefficient": (0.2, 0.4), "excitation_amplitude": 90.0})
    _, info = env.reset(seed=5, options={"context": {"friction_coefficient": 0.37, "contact_stiffness": 1.5e8}})
    assert info["context"]["friction_coefficient"] == 0.37
    assert info["context"]["contact_stiffness"] == 1.5e8
    assert info["context"]["excitation_amplitude"] == 90.0
    info2 = env.step(env.action_space.sample())[4]
    assert info2["context"] == info["context"]
    # the pin lasts one episode; the next reset draws again
    _, info3 = env.reset(seed=5)
    assert 0.2 <= info3["context"]["friction_coefficient"] <= 0.4 and info3["context"]["contact_stiffness"] == 1e8
    # pinning does not shift the stream: the frequency and the other draws are the same
    assert info3["excitation_frequency"] == info["excitation_frequency"]


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_the_context_changes_the_physics(env_id):
    """A fixed context equals the same physics given as overrides (bit for bit)."""
    kw = dict(excitation_frequency=23.6)
    a = gym.make(env_id, contexts={"friction_coefficient": 0.45, "contact_stiffness": 1.6e8,
                                   "excitation_amplitude": 150.0}, **kw)
    b = gym.make(env_id, excitation_amplitude=150.0,
                 physics={"damper": {"friction_coefficient": 0.45, "normal_stiffness": 1.6e8,
                                     "tangential_stiffness": 1.6e8}}, **kw)
    oa, _ = a.reset(seed=2)
    ob, _ = b.reset(seed=2)
    np.testing.assert_array_equal(oa, ob)
    for _ in range(5):
        act = a.action_space.sample()
        ra, rb = a.step(act), b.step(act)
        np.testing.assert_array_equal(ra[0], rb[0])
        assert ra[1] == rb[1]
        np.testing.assert_array_equal(ra[4]["tip_displacement"], rb[4]["tip_displacement"])


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_observe_context_appends_the_scaled_context(env_id):
    env = gym.make(env_id, contexts="envelope", observe_context=True)
    base = gym.make(env_id)
    assert env.observation_space.shape[0] == base.observation_space.shape[0] + len(CONTEXT_NAMES)
    obs, info = env.reset(seed=1)
    c = info["context"]
    for j, name in enumerate(CONTEXT_NAMES[:3]):
        lo, hi = ENVELOPE[name]
        assert obs[-4 + j] == pytest.approx((2 * c[name] - lo - hi) / (hi - lo), abs=1e-6)
    assert -1 <= obs[-4:-1].min() and obs[-4:-1].max() <= 1
    assert env.observation_space.contains(obs)


@pytest.mark.parametrize("env_id", ENV_IDS)
@pytest.mark.parametrize("observe", [False, True])
def test_checkers_clean_with_contexts(env_id, observe):
    from gymnasium.utils.env_checker import check_env
    from stable_baselines3.common.env_checker import check_env as sb3_check

    env = gym.make(env_id, contexts="envelope", observe_context=observe)
    check_env(env.unwrapped, skip_render_check=True)
    sb3_check(gym.make(env_id, contexts="envelope", observe_context=observe), warn=True)


@pytest.mark.parametrize("actuation", ["passive", "dissipative", "brake"])
def test_contexts_in_every_actuation(actuation):
    env = gym.make(damper_env.CYCLE_ENV_ID, contexts="envelope", actuation=actuation, excitation_frequency=23.5)
    _, info = env.reset(seed=4)
    _, r, *_, info = env.step(env.action_space.sample())
    assert math.isfinite(r) and info["context"]["friction_coefficient"] != 0.3


@pytest.mark.parametrize(("contexts", "match"), [
    ({"mu": (0.2, 0.3)}, r"unknown context name\(s\) \['mu'\]"),
    ({"friction_coefficient": float("nan")}, r"friction_coefficient.*nan.*finite"),
    ({"excitation_amplitude": 0.0}, r"excitation_amplitude.*0.0.*outside the allowed range \(0.0"),
    ({"excitation_amplitude": -5.0}, r"excitation_amplitude.*-5.0.*outside"),
    ({"friction_coefficient": (0.5, 0.3)}, r"low 0.5 > high 0.3"),
    ({"contact_stiffness": (1e8, 1e10)}, r"contact_stiffness.*10000000000.0 is outside the allowed range \[25000000.0"),
    ({"friction_coefficient": 1.5}, r"friction_coefficient.*1.5.*\(0.0, 1.0\]"),
    ({"rotor_speed": 900.0}, r"rotor_speed.*900.0.*outside"),
    ({"friction_coefficient": (0.2, 0.3, 0.4)}, r"must be a \(low, high\) pair"),
    ({"friction_coefficient": "0.3"}, r"is a str, not a real number"),
    ("everywhere", r"contexts='everywhere' must be None, 'envelope' or a dict"),
    ([0.3], r"must be None, 'envelope' or a dict"),
])
def test_bad_contexts_raise_naming_them(contexts, match):
    with pytest.raises(ValueError, match=match):
        gym.make(damper_env.CYCLE_ENV_ID, contexts=contexts)


def test_bad_pins_and_flags():
    env = gym.make(damper_env.ENV_ID, contexts="envelope")
    with pytest.raises(ValueError, match=r"options\['context'\]\['friction_coefficient'\]=-0.1.*outside"):
        env.reset(options={"context": {"friction_coefficient": -0.1}})
    with pytest.raises(ValueError, match=r"unknown context name\(s\) \['k'\]"):
        env.reset(options={"context": {"k": 1.0}})
    with pytest.raises(ValueError, match=r"options\['context'\]=0.3 must be a dict"):
        env.reset(options={"context": 0.3})
    with pytest.raises(ValueError, match=r"needs an env built with contexts"):
        gym.make(damper_env.ENV_ID).reset(options={"context": {"friction_coefficient": 0.3}})
    with pytest.raises(ValueError, match=r"observe_context=True needs contexts"):
        gym.make(damper_env.CYCLE_ENV_ID, observe_context=True)
    with pytest.raises(TypeError, match=r"observe_context='True' must be a bool"):
        gym.make(damper_env.CYCLE_ENV_ID, contexts="envelope", observe_context="True")
    with pytest.raises(ValueError, match=r"reward_normalization='level' must be one of \[None, 'excitation'\]"):
        gym.make(damper_env.CYCLE_ENV_ID, reward_normalization="level")


def test_vector_env_with_contexts_equals_single_envs():
    """The native vector env (one model per context, stepped group by group) against single envs."""
    from damper_env.envs.vector import DamperVectorEnv

    n, kw = 3, dict(contexts="envelope", resonance_fraction=0.5)
    venv = DamperVectorEnv(num_envs=n, max_episode_steps=None, **kw)
    singles = [gym.make(damper_env.ENV_ID, **kw).unwrapped for _ in range(n)]
    obs, infos = venv.reset(seed=7)
    for i, e in enumerate(singles):
        o, inf = e.reset(seed=7 + i)
        np.testing.assert_array_equal(obs[i], o)
        assert {k: infos["context"][k][i] for k in CONTEXT_NAMES} == inf["context"]
    rng = np.random.default_rng(0)
    for _ in range(30):
        act = rng.uniform(-1, 1, (n, 1)).astype(np.float32)
        o, r, _, _, _ = venv.step(act)
        for i, e in enumerate(singles):
            oi, ri, *_ = e.step(act[i])
            np.testing.assert_array_equal(o[i], oi)
            assert r[i] == ri


def test_reward_normalization_divides_by_the_level_squared():
    kw = dict(excitation_frequency=23.5, contexts={"excitation_amplitude": 60.0})
    a = gym.make(damper_env.CYCLE_ENV_ID, **kw)
    b = gym.make(damper_env.CYCLE_ENV_ID, reward_normalization="excitation", **kw)
    a.reset(seed=0)
    b.reset(seed=0)
    act = a.unwrapped.passive_action()
    ra, rb = a.step(act)[1], b.step(act)[1]
    assert rb == pytest.approx(ra * (120.0 / 60.0) ** 2, rel=1e-12)


# ------------------------------------------------------------------ physics oracles
@pytest.fixture
def no_gravity(monkeypatch):
    """Gravity switched off in the model (m g is 1/4026 of the centrifugal load, not zero)."""
    monkeypatch.setattr(model_mod, "GRAVITY", 0.0)
    model_mod._build.cache_clear()
    damper_env.envs.sim._RowPhysics._cache.clear()
    yield
    model_mod._build.cache_clear()
    damper_env.envs.sim._RowPhysics._cache.clear()


HISTORIES = ("tip_history", "radial_load_history", "friction_force_history", "load_command_history")


def _scaled_episodes(lam, frequency, rng_seed, n, mean, harmonic, max_load=None, ceiling=False):
    """Two episodes of ``n`` random schedules (mean load uniform in ``mean``, each harmonic term
    uniform in +-``harmonic``, N) at scale 1 and ``lam``: the excitation, every load and the
    centrifugal load (rotor_speed * sqrt(lam)) scaled by the scale, and the actuator's
    ``max_load`` too when given (``ceiling``: instead, the command's ceiling ``clip_load``, the
    actuator's range left as it is). Each episode's ``HISTORIES``, concatenated."""
    om = NOMINAL["rotor_speed"]
    runs = []
    for s in (1.0, lam):
        physics = None if max_load is None or ceiling else {"actuator": {"max_load": max_load * s}}
        env = gym.make(damper_env.CYCLE_ENV_ID, excitation_frequency=frequency, physics=physics,
                       contexts={"excitation_amplitude": 120.0 * s, "rotor_speed": om * math.sqrt(s)})
        e = env.unwrapped
        env.reset(seed=0)
        if ceiling:
            e.batch.clip_load[:] = max_load * s
        rng = np.random.default_rng(rng_seed)
        hist = {k: [] for k in HISTORIES}
        for _ in range(n):
            p0 = rng.uniform(*mean) * s
            c1, s1, c2, s2 = rng.uniform(-harmonic, harmonic, 4) * s
            _, _, _, _, info = env.step(e.action_for_schedule(p0, (c1, c2), (s1, s2)))
            for k in HISTORIES:
                hist[k].append(info[k])
        runs.append({k: np.concatenate(v) for k, v in hist.items()})
    return runs


def _assert_scaled_by(runs, lam):
    base, scaled = runs
    for k in HISTORIES:
        err = np.max(np.abs(scaled[k] / lam - base[k])) / np.max(np.abs(base[k]))
        assert err < 1e-6, k


@pytest.mark.parametrize("lam", [0.5, 2.0])
def test_homogeneity_in_excitation_and_load(no_gravity, lam):
    """Contacts with zero initial gap on a linear structure: scaling the excitation and every load
    by lam (the centrifugal load through rotor_speed * sqrt(lam), the actuator schedule by lam)
    scales the whole response by lam, at a fixed damper mass; the settled start scales too."""
    _assert_scaled_by(_scaled_episodes(lam, 23.6, 3, 12, (3e3, 9e3), 2e3), lam)


@pytest.mark.parametrize("lam", [0.5, 1 / 6])
def test_homogeneity_holds_through_the_actuators_saturation_when_its_limit_scales(no_gravity, lam):
    """Schedules whose waveform the actuator clips (peaks up to 37 kN against its 23.7 kN limit):
    scaled by lam, with the excitation, the centrifugal load and the actuator's max_load scaled
    by lam too, the whole response scales by lam. The clipped waveform at the low level is then
    the image of the nominal one (``benchmarks/lookup_contexts.py``: with the limit fixed, the
    nominal lookup table scaled to 60 or 20 N/m is no longer clipped and plays another waveform)."""
    p_max = ScenarioParams().actuator.max_load
    runs = _scaled_episodes(lam, 23.05, 8, 10, (15e3, 21e3), 8e3, max_load=p_max)
    assert np.mean(runs[1]["load_command_history"] >= p_max * lam * (1 - 1e-12)) > 0.05  # the clip acts
    _assert_scaled_by(runs, lam)


@pytest.mark.parametrize("lam", [0.5, 1 / 6])
def test_homogeneity_holds_through_a_lower_ceiling_of_the_command(no_gravity, lam):
    """The same with the actuator's range fixed and the command's ceiling (``CycleBatch.clip_load``,
    which the level-adaptive table lowers) scaled instead: the ceiling is a controller's, and it
    reproduces the scaled actuator limit's clipped waveform, so the response scales by lam."""
    p_max = ScenarioParams().actuator.max_load
    runs = _scaled_episodes(lam, 23.05, 8, 10, (15e3, 21e3), 8e3, max_load=p_max, ceiling=True)
    assert np.mean(runs[1]["load_command_history"] >= p_max * lam * (1 - 1e-12)) > 0.05  # the ceiling acts
    assert runs[1]["load_command_history"].max() <= p_max * lam * (1 + 1e-12)
    _assert_scaled_by(runs, lam)


def test_passive_optimum_load_scales_with_the_excitation():
    """The passive optimum's mass (its load m Omega^2 R) is proportional to the excitation level,
    up to the damper's inertia and gravity (harmonic balance, refined optimum)."""
    from damper_env.hbm import passive_sweep

    freqs = np.round(np.arange(22.8, 24.61, 0.1), 2)
    masses = 0.2 * 2.0 ** (np.arange(-8, 5) / 4)  # 0.05-0.4 kg, ratio 2^(1/4)
    opt = {}
    for a in (60.0, 120.0, 240.0):
        m = passive_sweep(masses, frequencies=freqs, excitation_amplitude=a).optimum.damper_mass
        # refined inside the bracket of the grid's optimum (the band peak has a plateau of
        # stuck dampers beyond, where a bounded scalar search can stall)
        r = passive_sweep((m / 2 ** 0.25, m * 2 ** 0.25), frequencies=freqs, refine=True, excitation_amplitude=a)
        opt[a] = r.refined_mass
    assert opt[120.0] == pytest.approx(2 * opt[60.0], rel=0.08)
    assert opt[240.0] == pytest.approx(2 * opt[120.0], rel=0.08)


@pytest.mark.parametrize("lam", [0.25, 1.6])
def test_level_normalized_policy_sees_the_same_episode_at_every_level(no_gravity, lam):
    """With ``level_normalized=True`` the observation's vibration features are in units of the
    response level and the action's loads scale with it, so by homogeneity the same actions
    give the same observations (to rounding) at every excitation level: the excitation is
    scaled by lam, and the centrifugal load too (rotor_speed * sqrt(lam)), as is the start."""
    om = NOMINAL["rotor_speed"]
    obs_runs, tip_runs = [], []
    for s in (1.0, lam):
        env = gym.make(damper_env.CYCLE_ENV_ID, excitation_frequency=23.6, level_normalized=True,
                       contexts={"excitation_amplitude": 120.0 * s, "rotor_speed": om * math.sqrt(s)})
        o, _ = env.reset(seed=0)
        rng = np.random.default_rng(5)
        obs, tips = [o], []
        for _ in range(10):
            act = np.concatenate([rng.uniform(-0.9, -0.6, 1), rng.uniform(-0.1, 0.1, 4)])  # loads below max_load
            o, _, _, _, info = env.step(act.astype(np.float32))
            obs.append(o)
            tips.append(info["tip_history"])
        obs_runs.append(np.array(obs))
        tip_runs.append(np.concatenate(tips))
    a, b = obs_runs
    level = env.unwrapped._i_freq + 1
    np.testing.assert_allclose(b[:, level], a[:, level] + math.log(lam), atol=1e-6)  # log level shifts
    cols = [j for j in range(a.shape[1]) if j not in (level, env.unwrapped._i_load)]
    np.testing.assert_allclose(b[1:, cols], a[1:, cols], atol=1e-5)
    assert np.max(np.abs(tip_runs[1] / lam - tip_runs[0])) / np.max(np.abs(tip_runs[0])) < 1e-6


def test_one_env_switching_contexts_equals_a_fresh_env_per_context():
    """The 1 ms env binds its compiled step to its context's model: after switching from A to B
    and back to A (A's model then comes from the cache), each episode is bit for bit the
    episode of a fresh env held at that context (the reference)."""
    env_id = damper_env.ENV_ID
    a = {"friction_coefficient": 0.45, "contact_stiffness": 1.6e8, "excitation_amplitude": 150.0}
    b = {"friction_coefficient": 0.28, "contact_stiffness": 0.6e8, "excitation_amplitude": 60.0}
    acts = np.random.default_rng(4).uniform(-1, 1, (30, 1)).astype(np.float32)

    def episode(env, options):
        obs, _ = env.reset(seed=5, options=options)
        out = [obs]
        for act in acts:
            o, r, _, _, info = env.step(act)
            out += [o, np.array([r]), info["tip_displacement"], np.array([info["energy"]["stored"]])]
        return out

    switching = gym.make(env_id, contexts="envelope", excitation_frequency=23.6, warmup=0.1)
    for ctx in (a, b, a):
        fresh = gym.make(env_id, contexts=ctx, excitation_frequency=23.6, warmup=0.1)
        got, want = episode(switching, {"context": ctx}), episode(fresh, None)
        for g, w in zip(got, want):
            np.testing.assert_array_equal(g, w)
