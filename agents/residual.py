"""A SAC policy for residual learning: it starts at the zero action, nearly deterministic, and
holds its actor while the critic learns.

With ``feedforward="lookup"`` the per-cycle env's zero action is the lookup table's schedule
(``damper_env.envs.feedforward``). SB3's actor starts from a random network with a standard
deviation near 1 before the squashing, and updates from its first gradient step, on a critic
that has not learnt anything yet; the residual pilots of issue 23 left the table within their
first 2000 decisions and never came back (README, Residual learning around the table).
Residual policy learning (Silver et al. 2018; Johannink et al. 2019) starts the residual at
zero and trains the critic first. ``ResidualSACPolicy``:

* ``initial_std``: the actor's last layer is zero, so its mean is the zero action for every
  observation, and its log standard deviation is ``log(initial_std)`` everywhere;
* ``actor_delay``: the actor's optimizer skips its first ``actor_delay`` steps (one per
  gradient step of SAC), so the actor stays at that start while the critic learns from the
  replay buffer. The count restarts when a saved model is loaded and trained further.

In the YAML or ``--hyperparams``: ``policy: 'ResidualMlpPolicy'`` and
``policy_kwargs: "dict(initial_std=0.02, actor_delay=5000, net_arch=[64, 64])"``.
"""

from __future__ import annotations

import math

import torch as th
from stable_baselines3.sac.policies import Actor, SACPolicy

__all__ = ["ResidualSACPolicy"]


class ResidualSACPolicy(SACPolicy):
    """SAC's MLP policy started at the zero action with a small spread, its actor held for a while."""

    def __init__(self, *args, initial_std: float = 0.02, actor_delay: int = 0, **kwargs):
        if not (isinstance(initial_std, (int, float)) and not isinstance(initial_std, bool)
                and math.isfinite(initial_std) and initial_std > 0):
            raise ValueError(f"initial_std={initial_std!r} must be a finite number > 0")
        if not (isinstance(actor_delay, int) and not isinstance(actor_delay, bool) and actor_delay >= 0):
            raise ValueError(f"actor_delay={actor_delay!r} must be an int >= 0 (gradient steps)")
        self.initial_std, self.actor_delay, self.actor_steps_held = float(initial_std), actor_delay, 0
        super().__init__(*args, **kwargs)

    def make_actor(self, features_extractor=None) -> Actor:
        actor = super().make_actor(features_extractor)
        if actor.use_sde:
            raise ValueError("ResidualSACPolicy needs use_sde=False (its log_std is a layer, not gSDE's)")
        with th.no_grad():
            actor.mu.weight.zero_()
            actor.mu.bias.zero_()
            actor.log_std.weight.zero_()
            actor.log_std.bias.fill_(math.log(self.initial_std))
        return actor

    def _build(self, lr_schedule) -> None:
        super()._build(lr_schedule)
        opt = self.actor.optimizer
        step = opt.step

        def held_step(*args, **kwargs):
            if self.actor_steps_held < self.actor_delay:
                self.actor_steps_held += 1
                return None
            return step(*args, **kwargs)

        opt.step = held_step

    def _get_constructor_parameters(self) -> dict:
        data = super()._get_constructor_parameters()
        data.update(initial_std=self.initial_std, actor_delay=self.actor_delay)
        return data
