"""The native vector env ``DamperVectorEnv`` and the Stable-Baselines3 adapter ``SB3VecEnv``.

Oracles: Gymnasium's ``SyncVectorEnv`` of single envs (next-step autoreset) and SB3's
``DummyVecEnv`` of single envs, seeded and driven identically; independent single envs
for per-index resets.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode, SyncVectorEnv

import damper_env  # noqa: F401  (registers the env)
from damper_env import ENV_ID
from damper_env.envs import DamperVectorEnv, SB3VecEnv

WARM = 0.1
T_MAX = 50


def assert_tree_close(a, b, path="info", **tol):
    if isinstance(a, dict):
        for k in a:
            assert k in b, f"{path}: key {k!r} missing"
            assert_tree_close(a[k], b[k], f"{path}[{k!r}]", **tol)
    else:
        np.testing.assert_allclose(np.asarray(a, float), np.asarray(b, float), err_msg=path, **tol)


def sync_env(n, **kw):
    kw.setdefault("warmup", WARM)
    return SyncVectorEnv([lambda: gym.make(ENV_ID, max_episode_steps=T_MAX, **kw)] * n)


# ------------------------------------------------------------------------ make_vec
def test_make_vec_uses_the_native_vector_env():
    venv = gym.make_vec(ENV_ID, num_envs=4, vectorization_mode="vector_entry_point", warmup=WARM)
    assert isinstance(venv.unwrapped, DamperVectorEnv)
    assert venv.num_envs == 4
    assert venv.metadata["autoreset_mode"] is AutoresetMode.NEXT_STEP
    assert venv.single_action_space == gym.spaces.Box(-1.0, 1.0, (1,), np.float32)
    assert venv.action_space.shape == (4, 1)
    assert venv.observation_space.shape == (4, 8)
    # the registered time limit reaches the native env
    assert venv.unwrapped.max_episode_steps == damper_env.MAX_EPISODE_STEPS
    venv2 = gym.make_vec(ENV_ID, num_envs=2, vectorization_mode="vector_entry_point",
                         max_episode_steps=7, warmup=WARM)
    assert venv2.unwrapped.max_episode_steps == 7
    venv.close()
    venv2.close()


def test_sync_vector_env_default_autoreset_is_next_step():
    # the equivalence test below relies on this Gymnasium 1.x default
    env = sync_env(2)
    assert env.metadata["autoreset_mode"] is AutoresetMode.NEXT_STEP
    env.close()


# --------------------------------------------------------------------- equivalence
@pytest.mark.parametrize("make_native", ["make_vec", "direct"])
def test_native_vector_env_equals_sync_vector_env(make_native):
    n, steps = 4, 120  # two autoresets at steps 51 and 102
    kw = {"warmup": WARM, "effort_weight": 0.3, "resonance_fraction": 0.5}
    if make_native == "make_vec":
        native = gym.make_vec(ENV_ID, num_envs=n, vectorization_mode="vector_entry_point",
                              max_episode_steps=T_MAX, **kw)
    else:
        native = DamperVectorEnv(num_envs=n, max_episode_steps=T_MAX, **kw)
    ref = sync_env(n, **kw)
    o1, i1 = native.reset(seed=42)
    o2, i2 = ref.reset(seed=42)
    np.testing.assert_allclose(o1, o2, rtol=1e-6, atol=1e-6)
    assert_tree_close(i1, i2, rtol=1e-9, atol=1e-12)
    rng = np.random.default_rng(0)
    n_trunc = n_reset = 0
    prev_trunc = np.zeros(n, bool)
    for k in range(steps):
        a = rng.uniform(-1.2, 1.2, (n, 1)).astype(np.float32)
        s1 = native.step(a)
        s2 = ref.step(a)
        np.testing.assert_allclose(s1[0], s2[0], rtol=1e-6, atol=1e-6, err_msg=f"obs at step {k}")
        np.testing.assert_allclose(s1[1], s2[1], rtol=1e-9, atol=1e-12, err_msg=f"reward at step {k}")
        np.testing.assert_array_equal(s1[2], s2[2])
        np.testing.assert_array_equal(s1[3], s2[3])
        assert_tree_close(s1[4], s2[4], f"info at step {k}", rtol=1e-9, atol=1e-9)
        assert s1[0].dtype == np.float32
        assert s1[2].dtype == bool and s1[3].dtype == bool
        if prev_trunc.any():  # next-step autoreset: reward 0 and a fresh episode clock
            n_reset += 1
            np.testing.assert_array_equal(s1[1][prev_trunc], 0.0)
            np.testing.assert_array_equal(s1[4]["time"][prev_trunc], 0.0)
        n_trunc += int(s1[3].any())
        prev_trunc = s1[3]
    assert n_trunc == 2 and n_reset == 2
    native.close()
    ref.close()


def test_per_index_reset_with_fixed_frequencies_equals_single_envs():
    freqs, seeds = (22.5, 25.0, 28.0), (10, 11, 12)
    venv = DamperVectorEnv(num_envs=3, max_episode_steps=None, warmup=WARM)
    venv.reset(seed=0)
    for i, (f, s) in enumerate(zip(freqs, seeds)):
        venv.reset_index(i, seed=s, options={"excitation_frequency": f})
    singles = [gym.make(ENV_ID, warmup=WARM) for _ in range(3)]
    obs0 = np.stack([e.reset(seed=s, options={"excitation_frequency": f})[0]
                     for e, f, s in zip(singles, freqs, seeds)])
    np.testing.assert_allclose(venv.sim.observation(), obs0, rtol=1e-6, atol=1e-6)
    rng = np.random.default_rng(1)
    for k in range(100):
        a = rng.uniform(-1, 1, (3, 1)).astype(np.float32)
        obs, rew, _, trunc, info = venv.step(a)
        assert not trunc.any()
        np.testing.assert_array_equal(info["excitation_frequency"], freqs)
        for i, e in enumerate(singles):
            o, r, _, _, inf = e.step(a[i])
            np.testing.assert_allclose(obs[i], o, rtol=1e-6, atol=1e-6, err_msg=f"obs env {i} step {k}")
            assert rew[i] == pytest.approx(r, rel=1e-9, abs=1e-12)
            assert info["radial_load"][i] == pytest.approx(inf["radial_load"], rel=1e-9)
            np.testing.assert_allclose(info["energy"]["friction"][i], inf["energy"]["friction"], rtol=1e-9, atol=1e-12)


def test_vector_env_no_time_limit():
    venv = DamperVectorEnv(num_envs=2, max_episode_steps=None, warmup=0.0)
    venv.reset(seed=0)
    for _ in range(1100):
        _, _, term, trunc, _ = venv.step(np.zeros((2, 1), np.float32))
        assert not term.any() and not trunc.any()


def test_vector_env_rgb_array_render():
    venv = DamperVectorEnv(num_envs=2, render_mode="rgb_array", warmup=WARM)
    venv.reset(seed=0, options={"excitation_frequency": 25.0})
    frames = venv.render()
    assert len(frames) == 2
    for f in frames:
        assert f.shape == (360, 480, 3) and f.dtype == np.uint8
    # different seeds give different phases, so different pictures
    assert np.abs(frames[0].astype(int) - frames[1].astype(int)).sum() > 0


@pytest.mark.parametrize(
    "kwargs, exc, name",
    [
        ({"num_envs": 0}, ValueError, "num_envs"),
        ({"num_envs": 2.0}, ValueError, "num_envs"),
        ({"num_envs": True}, ValueError, "num_envs"),
        ({"max_episode_steps": 0}, ValueError, "max_episode_steps"),
        ({"max_episode_steps": 1.5}, ValueError, "max_episode_steps"),
        ({"render_mode": "human"}, ValueError, "render_mode"),
        ({"damper_mass": -1}, ValueError, "damper_mass"),
        ({"foo": 1}, TypeError, "foo"),
    ],
)
def test_vector_env_bad_kwargs(kwargs, exc, name):
    with pytest.raises(exc, match=name):
        DamperVectorEnv(**{"num_envs": 2, "warmup": 0.0, **kwargs})


@pytest.mark.parametrize("flag", [True, False, np.True_])
def test_a_bool_max_episode_steps_is_refused_up_front(flag):
    """``True`` is an int to Python, but not a step count: refused by the vector env itself,
    through ``gym.make_vec`` and the SB3 adapter alike, naming the argument and the value."""
    match = rf"max_episode_steps={flag!r} is a bool, not a step count; it must be a positive integer or None"
    with pytest.raises(ValueError, match=match):
        gym.make_vec(ENV_ID, num_envs=2, max_episode_steps=flag, warmup=0.0)
    with pytest.raises(ValueError, match=match):
        DamperVectorEnv(num_envs=2, max_episode_steps=flag, warmup=0.0)
    with pytest.raises(ValueError, match=match):
        SB3VecEnv(num_envs=2, max_episode_steps=flag, warmup=0.0)
    sb3 = SB3VecEnv(num_envs=2, max_episode_steps=5, warmup=0.0)
    with pytest.raises(ValueError, match=match):
        sb3.set_attr("max_episode_steps", flag)


def test_vector_env_bad_actions():
    venv = DamperVectorEnv(num_envs=3, warmup=0.0)
    venv.reset(seed=1)
    with pytest.raises(ValueError, match="action"):
        venv.step(np.array([[0.0], [np.nan], [0.0]]))
    with pytest.raises(ValueError, match="action"):
        venv.step(np.array([[0.0], [np.inf], [0.0]]))
    with pytest.raises(ValueError, match="action"):
        venv.step(np.zeros((3, 2)))
    # wrong batch size: a ValueError, but numpy's reshape message does not name the action
    with pytest.raises(ValueError, match="action|reshape"):
        venv.step(np.zeros((2, 1)))
    # shape (n,) is accepted as well as (n, 1)
    o1 = DamperVectorEnv(num_envs=3, warmup=0.0)
    o1.reset(seed=5)
    o2 = DamperVectorEnv(num_envs=3, warmup=0.0)
    o2.reset(seed=5)
    a = np.array([0.1, -0.5, 0.9])
    np.testing.assert_array_equal(o1.step(a)[0], o2.step(a[:, None])[0])


def test_vector_env_accepts_a_list_of_seeds_like_sync_vector_env():
    venv = DamperVectorEnv(num_envs=3, warmup=WARM, max_episode_steps=T_MAX)
    ref = sync_env(3)
    o1, _ = venv.reset(seed=[3, 1, 4])
    o2, _ = ref.reset(seed=[3, 1, 4])
    np.testing.assert_allclose(o1, o2, rtol=1e-6, atol=1e-6)
    with pytest.raises(ValueError, match="seed"):
        venv.reset(seed=[1, 2])


# ----------------------------------------------------------------------- SB3 adapter
def _dummy(n, seed):
    from stable_baselines3.common.vec_env import DummyVecEnv

    env = DummyVecEnv([lambda: gym.make(ENV_ID, max_episode_steps=T_MAX, warmup=WARM)] * n)
    env.seed(seed)  # env i gets seed + i at the next reset
    return env


@pytest.mark.parametrize("seeding", ["constructor", "seed_method"])
def test_sb3_adapter_equals_dummy_vec_env(seeding):
    n, steps = 3, 120
    if seeding == "constructor":
        ours = SB3VecEnv(num_envs=n, seed=7, warmup=WARM, max_episode_steps=T_MAX)
    else:
        ours = SB3VecEnv(num_envs=n, warmup=WARM, max_episode_steps=T_MAX)
        assert ours.seed(7) == [7, 8, 9]
    ref = _dummy(n, 7)
    assert ours.observation_space == ref.observation_space
    assert ours.action_space == ref.action_space
    o1, o2 = ours.reset(), ref.reset()
    np.testing.assert_allclose(o1, o2, rtol=1e-6, atol=1e-6)
    rng = np.random.default_rng(3)
    n_done = 0
    for k in range(steps):
        a = rng.uniform(-1, 1, (n, 1)).astype(np.float32)
        obs1, r1, d1, inf1 = ours.step(a)
        obs2, r2, d2, inf2 = ref.step(a)
        np.testing.assert_allclose(obs1, obs2, rtol=1e-6, atol=1e-6, err_msg=f"obs at step {k}")
        np.testing.assert_allclose(r1, r2, rtol=1e-6, atol=1e-9, err_msg=f"reward at step {k}")
        assert r1.dtype == np.float32
        np.testing.assert_array_equal(d1, d2)
        for i in range(n):
            for key in ("reward_vibration", "reward_effort", "excitation_frequency"):
                assert inf1[i][key] == pytest.approx(inf2[i][key], rel=1e-9, abs=1e-12), (k, i, key)
            assert inf1[i].get("TimeLimit.truncated", False) == inf2[i]["TimeLimit.truncated"]
            assert ("terminal_observation" in inf1[i]) == ("terminal_observation" in inf2[i]) == bool(d1[i])
            if d1[i]:
                np.testing.assert_allclose(inf1[i]["terminal_observation"], inf2[i]["terminal_observation"],
                                           rtol=1e-6, atol=1e-6)
        n_done += int(d1.any())
    assert n_done == 2  # at steps 50 and 100
    # seeds are used once: a second reset continues the RNG streams in both
    np.testing.assert_allclose(ours.reset(), ref.reset(), rtol=1e-6, atol=1e-6)


def test_sb3_adapter_attr_and_method_helpers():
    env = SB3VecEnv(num_envs=2, seed=0, warmup=0.0, max_episode_steps=5)
    assert env.get_attr("frequency_band") == [(22.0, 29.0)] * 2
    assert env.env_is_wrapped(gym.Wrapper) == [False, False]
    env.reset()
    imgs = env.get_images()
    assert len(imgs) == 2 and imgs[0].shape == (360, 480, 3)


@pytest.mark.smoke
@pytest.mark.parametrize("algo", ["PPO", "SAC"])
def test_sb3_learn_runs_on_the_adapter(algo):
    import stable_baselines3 as sb3
    import torch

    torch.set_num_threads(1)
    env = SB3VecEnv(num_envs=3, seed=7, warmup=WARM, max_episode_steps=T_MAX)
    if algo == "PPO":
        model = sb3.PPO("MlpPolicy", env, n_steps=32, batch_size=48, n_epochs=1, seed=0, device="cpu")
    else:
        model = sb3.SAC("MlpPolicy", env, learning_starts=30, batch_size=32, seed=0, device="cpu",
                        policy_kwargs={"net_arch": [32, 32]})
    model.learn(total_timesteps=200)
    assert model.num_timesteps >= 200
    action, _ = model.predict(env.reset(), deterministic=True)
    assert action.shape == (3, 1) and np.all(np.abs(action) <= 1)


def test_draw_resets_leaves_the_streams_of_a_full_reset():
    """``draw_resets(seed)`` then a reset per sub-env at its own frequency is bit for bit
    ``reset(seed=seed)`` then those resets (the evaluation's protocol, without the first
    reset's physics)."""
    from damper_env.envs.vector import DamperVectorEnv

    freqs = (22.7, 23.6, 25.1)
    full, light = DamperVectorEnv(3, max_episode_steps=None), DamperVectorEnv(3, max_episode_steps=None)
    full.reset(seed=7)
    light.draw_resets(7)
    for env in (full, light):
        for i, f in enumerate(freqs):
            env.reset_index(i, options={"excitation_frequency": f})
    np.testing.assert_array_equal(light.sim.states, full.sim.states)
    np.testing.assert_array_equal(light.sim.exc, full.sim.exc)
    for _ in range(5):
        a = np.full((3, 1), 0.3)
        np.testing.assert_array_equal(light.step(a)[0], full.step(a)[0])
    assert [r.random() for r in light._rngs] == [r.random() for r in full._rngs]
