"""Asymmetric actor-critic for SAC: the critic sees the whole observation, the actor all but its tail.

With ``observe_context=True`` the env appends the context (excitation level, friction
coefficient, contact stiffness, rotor speed) to the observation. A controller in service does
not measure those; the critic, which only trains, may (Pinto et al. 2018, "Asymmetric actor
critic for image-based robot learning"). ``AsymmetricSACPolicy(actor_hidden_dims=4)`` gives
the actor a features extractor that drops the last 4 entries, so the deployed policy, the
actor, never reads the context (``tests/agents/test_asymmetric.py`` perturbs them). In the
YAML: ``policy: 'AsymmetricMlpPolicy'`` and ``policy_kwargs: "dict(actor_hidden_dims=4, ...)"``.
"""

from __future__ import annotations

import numpy as np
import torch as th
from stable_baselines3.common.torch_layers import BaseFeaturesExtractor
from stable_baselines3.sac.policies import Actor, SACPolicy

__all__ = ["ObservedPrefix", "AsymmetricSACPolicy", "POLICY_NAMES"]


class ObservedPrefix(BaseFeaturesExtractor):
    """The flat observation without its last ``hidden`` entries."""

    def __init__(self, observation_space, hidden: int):
        n = int(np.prod(observation_space.shape))
        if not (isinstance(hidden, int) and 0 <= hidden < n):
            raise ValueError(f"actor_hidden_dims={hidden!r} must be an int in [0, {n}) for a {n}-entry observation")
        super().__init__(observation_space, features_dim=n - hidden)

    def forward(self, observations: th.Tensor) -> th.Tensor:
        return th.flatten(observations, start_dim=1)[:, : self.features_dim]


class AsymmetricSACPolicy(SACPolicy):
    """SAC's MLP policy whose actor does not see the last ``actor_hidden_dims`` observation entries."""

    def __init__(self, *args, actor_hidden_dims: int = 4, **kwargs):
        self.actor_hidden_dims = actor_hidden_dims
        super().__init__(*args, **kwargs)

    def make_actor(self, features_extractor=None) -> Actor:
        extractor = ObservedPrefix(self.observation_space, self.actor_hidden_dims)
        return Actor(**self._update_features_extractor(self.actor_kwargs, extractor)).to(self.device)

    def _get_constructor_parameters(self) -> dict:
        data = super()._get_constructor_parameters()
        data["actor_hidden_dims"] = self.actor_hidden_dims
        return data


#: policy names the YAML's ``policy`` may give beside SB3's own
POLICY_NAMES = {"AsymmetricMlpPolicy": AsymmetricSACPolicy}
