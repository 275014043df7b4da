"""``agents.policies.SB3Policy`` against the slow reference it replaces, SB3's ``predict``."""

import gymnasium as gym
import numpy as np
import pytest

from agents.policies import SB3Policy, constant_policy, sb3_policy


def _model(algo, **kw):
    import torch
    from stable_baselines3 import PPO, SAC, TD3

    torch.set_num_threads(1)
    cls = {"sac": SAC, "td3": TD3, "ppo": PPO}[algo]
    return cls("MlpPolicy", gym.make("Pendulum-v1"), seed=3, device="cpu", policy_kwargs={"net_arch": [16, 16]}, **kw)


@pytest.mark.parametrize("algo,kw", [("sac", {}), ("sac", {"use_sde": True}), ("td3", {}), ("ppo", {})],
                         ids=["sac", "sac_gsde", "td3", "ppo"])
def test_deterministic_actions_equal_predict_bit_for_bit(algo, kw):
    model = _model(algo, **kw)
    # a trained-looking actor: weights away from their initial values, so that tanh saturates somewhere
    import torch

    with torch.no_grad():
        for prm in model.policy.parameters():
            prm.mul_(3.0)
    rng = np.random.default_rng(0)
    obs = rng.uniform(-3.0, 3.0, size=(64, 3)).astype(np.float32)
    fast = sb3_policy(model)
    assert isinstance(fast, SB3Policy)
    model.policy.set_training_mode(True)  # predict sets the evaluation mode itself; so must the fast path
    got = fast(obs)
    assert not model.policy.training
    want = model.predict(obs, deterministic=True)[0]
    assert got.dtype == want.dtype and got.shape == want.shape == (64, 1)
    np.testing.assert_array_equal(got, want)
    if model.policy.squash_output:  # unscaled to Pendulum's [-2, 2], not left in tanh's [-1, 1]
        assert np.abs(got).max() > 1.0
    one = fast(obs[5])  # a single observation: no batch axis, as predict
    np.testing.assert_array_equal(one, model.predict(obs[5], deterministic=True)[0])
    assert one.shape == (1,)


def test_observation_normaliser_is_applied_as_in_predict_with_it():
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import VecNormalize

    model = _model("sac")
    norm = VecNormalize(make_vec_env("Pendulum-v1", n_envs=1, seed=0))
    norm.obs_rms.mean[:] = [0.5, -0.2, 1.0]
    norm.obs_rms.var[:] = [4.0, 0.25, 9.0]
    norm.training = False
    obs = np.random.default_rng(1).normal(size=(8, 3)).astype(np.float32)
    want = model.predict(norm.normalize_obs(obs), deterministic=True)[0]
    np.testing.assert_array_equal(sb3_policy(model, norm)(obs), want)
    assert not np.array_equal(sb3_policy(model)(obs), want)  # the normaliser matters here


def test_constant_policy_repeats_its_action():
    a = constant_policy([0.25, -0.5])(np.zeros((3, 7)))
    assert a.dtype == np.float32
    np.testing.assert_array_equal(a, [[0.25, -0.5]] * 3)
