"""Policies on a batch of observations: a trained SB3 model's, and a constant action's.

``policy(obs (n, obs_dim)) -> actions (n, act_dim)`` is what the evaluation runners take
(``agents.evaluation.rollouts``); :class:`ConstantPolicy` also has SB3's ``predict``, for
``stable_baselines3.common.evaluation.evaluate_policy``.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

__all__ = ["sb3_policy", "ConstantPolicy", "constant_policy"]


def sb3_policy(model, obs_normalizer=None) -> Callable[[np.ndarray], np.ndarray]:
    """``policy(obs_batch) -> actions`` of a trained SB3 model, deterministic.

    ``obs_normalizer``: the training run's ``VecNormalize`` (from its ``vecnormalize.pkl``),
    whose frozen statistics normalise the observations as in training; None for raw ones.
    """

    def policy(obs):
        if obs_normalizer is not None:
            obs = obs_normalizer.normalize_obs(obs)
        return model.predict(obs, deterministic=True)[0]

    return policy


class ConstantPolicy:
    """The same action for every row of the batch (float32)."""

    def __init__(self, action):
        self.action = np.asarray(action, np.float32).reshape(1, -1)

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        return np.repeat(self.action, len(obs), axis=0)

    def predict(self, obs, state=None, episode_start=None, deterministic=True):
        """SB3's interface: ``(actions, state)``."""
        return self(obs), None


def constant_policy(action) -> ConstantPolicy:
    """The same action at every decision and frequency."""
    return ConstantPolicy(action)
