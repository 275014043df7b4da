"""The residual-learning policy: it starts at the zero action (the lookup table, with
``feedforward="lookup"``), with the spread it is given, and its actor does not move for its
first ``actor_delay`` gradient steps while the critic does."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
import torch

import damper_env
from agents.residual import ResidualSACPolicy


def _model(**policy_kwargs):
    from stable_baselines3 import SAC

    torch.set_num_threads(1)
    env = gym.make(damper_env.CYCLE_ENV_ID, feedforward="lookup")
    return SAC(ResidualSACPolicy, env, policy_kwargs={"net_arch": [16, 16], **policy_kwargs},
               learning_starts=8, batch_size=8, seed=0, device="cpu")


def test_starts_at_the_zero_action_with_the_given_spread():
    model = _model(initial_std=0.05)
    obs = np.random.default_rng(0).uniform(-1, 1, (5, model.observation_space.shape[0])).astype(np.float32)
    np.testing.assert_array_equal(model.predict(obs, deterministic=True)[0], 0.0)
    with torch.no_grad():
        _, log_std, _ = model.policy.actor.get_action_dist_params(torch.as_tensor(obs))
    np.testing.assert_allclose(log_std.exp().numpy(), 0.05, rtol=1e-6)


def test_actor_held_for_its_delay_while_the_critic_learns():
    model = _model(actor_delay=6)
    actor0 = [p.detach().clone() for p in model.policy.actor.parameters()]
    critic0 = [p.detach().clone() for p in model.policy.critic.parameters()]
    model.learn(8 + 6)  # 6 gradient steps: SB3 trains after each step past learning_starts
    assert model.policy.actor_steps_held == 6
    assert all(torch.equal(a, b) for a, b in zip(actor0, model.policy.actor.parameters()))
    assert not all(torch.equal(a, b) for a, b in zip(critic0, model.policy.critic.parameters()))
    model.learn(3, reset_num_timesteps=False)  # past the delay the actor's steps are taken
    assert not all(torch.equal(a, b) for a, b in zip(actor0, model.policy.actor.parameters()))


def test_save_load_keeps_its_arguments(tmp_path):
    from stable_baselines3 import SAC

    model = _model(initial_std=0.1, actor_delay=3)
    model.save(tmp_path / "m.zip")
    back = SAC.load(tmp_path / "m.zip", device="cpu")
    assert (back.policy.initial_std, back.policy.actor_delay) == (0.1, 3)


@pytest.mark.parametrize(("kw", "match"), [({"initial_std": 0.0}, r"initial_std=0.0 must be a finite number > 0"),
                                           ({"initial_std": "0.1"}, r"initial_std='0.1' must be a finite number"),
                                           ({"actor_delay": -1}, r"actor_delay=-1 must be an int >= 0"),
                                           ({"actor_delay": True}, r"actor_delay=True must be an int >= 0"),
                                           ({"actor_lr_scale": float("nan")},
                                            r"actor_lr_scale=nan must be a finite number > 0")])
def test_bad_arguments_raise_naming_them(kw, match):
    with pytest.raises(ValueError, match=match):
        _model(**kw)


def test_with_the_asymmetric_critic_the_actor_ignores_the_context():
    from stable_baselines3 import SAC

    env = gym.make(damper_env.CYCLE_ENV_ID, contexts="envelope", observe_context=True, feedforward="lookup")
    model = SAC(ResidualSACPolicy, env, policy_kwargs={"actor_hidden_dims": 4, "net_arch": [16, 16]},
                learning_starts=4, batch_size=4, seed=0, device="cpu")
    model.learn(8)  # past the start, so that the actor is no longer zero
    rng = np.random.default_rng(1)
    obs = rng.uniform(-1, 1, (4, model.observation_space.shape[0])).astype(np.float32)
    other = obs.copy()
    other[:, -4:] = rng.uniform(-1, 1, (4, 4))
    a = model.predict(obs, deterministic=True)[0]
    np.testing.assert_array_equal(a, model.predict(other, deterministic=True)[0])
    assert np.any(a != 0.0)


def test_actor_lr_scale_scales_the_actors_first_adam_step():
    """Adam's first step moves each parameter by lr * sign(grad) (to its eps): the scale shows."""
    steps = []
    for scale in (1.0, 0.1):
        model = _model(actor_lr_scale=scale)
        before = [p.detach().clone() for p in model.policy.actor.parameters()]
        model.learn(8 + 1)  # one gradient step
        moved = torch.cat([(p - b).abs().flatten() for p, b in zip(model.policy.actor.parameters(), before)])
        steps.append(moved.max().item())
        assert model.policy.actor.optimizer.param_groups[0]["lr"] == 3e-4  # SAC's default, restored after the step
    np.testing.assert_allclose(steps, [3e-4, 3e-5], rtol=1e-2)  # float32 parameters of order 0.1
