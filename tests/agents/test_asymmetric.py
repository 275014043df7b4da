"""The asymmetric actor-critic policy: the actor (the deployed controller) never reads the
observation's tail (the context), the critic does."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
import torch

import damper_env
from agents.asymmetric import AsymmetricSACPolicy


@pytest.fixture(scope="module")
def model():
    from stable_baselines3 import SAC

    torch.set_num_threads(1)
    env = gym.make(damper_env.CYCLE_ENV_ID, contexts="envelope", observe_context=True)
    return SAC(AsymmetricSACPolicy, env, policy_kwargs={"actor_hidden_dims": 4, "net_arch": [16, 16]},
               learning_starts=10, seed=0, device="cpu")


def test_actor_ignores_the_context_and_the_critic_reads_it(model):
    rng = np.random.default_rng(0)
    obs = rng.uniform(-1, 1, (6, model.observation_space.shape[0])).astype(np.float32)
    other = obs.copy()
    other[:, -4:] = rng.uniform(-1, 1, (6, 4))
    a, _ = model.predict(obs, deterministic=True)
    b, _ = model.predict(other, deterministic=True)
    np.testing.assert_array_equal(a, b)
    with torch.no_grad():
        act = torch.as_tensor(a)
        q1 = model.critic(torch.as_tensor(obs), act)[0]
        q2 = model.critic(torch.as_tensor(other), act)[0]
    assert not torch.equal(q1, q2)


def test_save_load_keeps_the_split(model, tmp_path):
    from stable_baselines3 import SAC

    model.save(tmp_path / "m.zip")
    back = SAC.load(tmp_path / "m.zip", device="cpu")
    assert back.policy.actor.features_extractor.features_dim == model.observation_space.shape[0] - 4
    obs = np.zeros((1, model.observation_space.shape[0]), np.float32)
    np.testing.assert_array_equal(back.predict(obs, deterministic=True)[0], model.predict(obs, deterministic=True)[0])


def test_bad_hidden_dims_raise_naming_them():
    from stable_baselines3 import SAC

    env = gym.make(damper_env.CYCLE_ENV_ID)
    with pytest.raises(ValueError, match=r"actor_hidden_dims=17 must be an int in \[0, 17\)"):
        SAC(AsymmetricSACPolicy, env, policy_kwargs={"actor_hidden_dims": 17}, device="cpu")
