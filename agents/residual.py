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
  replay buffer. The count restarts when a saved model is loaded and trained further;
* ``actor_lr_scale``: the actor's steps use the learning rate times this factor (SB3 gives
  actor and critic one rate). Adam's step is about the learning rate whatever the size of
  the gradient, so near an optimum, where the critic's action gradient is small and noisy,
  the actor still moves at full speed; a smaller factor slows that drift.

In the YAML or ``--hyperparams``: ``policy: 'ResidualMlpPolicy'`` and
``policy_kwargs: "dict(initial_std=0.02, actor_delay=5000, net_arch=[64, 64])"``; with the
default run's asymmetric critic, add ``actor_hidden_dims=4``.
"""

from __future__ import annotations

import math

import torch as th
from stable_baselines3.sac.policies import Actor

from .asymmetric import AsymmetricSACPolicy

__all__ = ["ResidualSACPolicy"]


def _positive(name: str, value) -> float:
    if not (isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value) and value > 0):
        raise ValueError(f"{name}={value!r} must be a finite number > 0")
    return float(value)


class ResidualSACPolicy(AsymmetricSACPolicy):
    """SAC's MLP policy started at the zero action with a small spread, its actor held for a while.

    It is an :class:`~agents.asymmetric.AsymmetricSACPolicy`: ``actor_hidden_dims`` (0 by
    default: the actor reads the whole observation) hides the observation's tail from the actor.
    """

    def __init__(self, *args, initial_std: float = 0.02, actor_delay: int = 0, actor_lr_scale: float = 1.0,
                 actor_hidden_dims: int = 0, **kwargs):
        if not (isinstance(actor_delay, int) and not isinstance(actor_delay, bool) and actor_delay >= 0):
            raise ValueError(f"actor_delay={actor_delay!r} must be an int >= 0 (gradient steps)")
        self.initial_std, self.actor_delay, self.actor_steps_held = _positive("initial_std", initial_std), actor_delay, 0
        self.actor_lr_scale = _positive("actor_lr_scale", actor_lr_scale)
        super().__init__(*args, actor_hidden_dims=actor_hidden_dims, **kwargs)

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
            if self.actor_lr_scale == 1.0:
                return step(*args, **kwargs)
            rates = [g["lr"] for g in opt.param_groups]
            for g in opt.param_groups:
                g["lr"] *= self.actor_lr_scale
            try:
                return step(*args, **kwargs)
            finally:
                for g, lr in zip(opt.param_groups, rates):
                    g["lr"] = lr

        opt.step = held_step

    def _get_constructor_parameters(self) -> dict:
        data = super()._get_constructor_parameters()
        data.update(initial_std=self.initial_std, actor_delay=self.actor_delay, actor_lr_scale=self.actor_lr_scale)
        return data
