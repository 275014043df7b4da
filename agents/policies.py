"""Policies on a batch of observations: a trained SB3 model's, and a constant action's.

``policy(obs (n, obs_dim)) -> actions (n, act_dim)`` is what the evaluation runners take
(``agents.evaluation.rollouts``); :class:`ConstantPolicy` also has SB3's ``predict``, for
``stable_baselines3.common.evaluation.evaluate_policy``.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from damper_env.envs.feedforward import schedule_table

__all__ = ["sb3_policy", "SB3Policy", "ScheduleTablePolicy", "ConstantPolicy", "constant_policy"]


def sb3_policy(model, obs_normalizer=None) -> Callable[[np.ndarray], np.ndarray]:
    """``policy(obs_batch) -> actions`` of a trained SB3 model, deterministic: bit for bit
    ``model.predict(obs, deterministic=True)[0]``, without its per-call costs (``SB3Policy``).

    ``obs_normalizer``: the training run's ``VecNormalize`` (from its ``vecnormalize.pkl``),
    whose frozen statistics normalise the observations as in training; None for raw ones.
    """
    return SB3Policy(model, obs_normalizer)


class SB3Policy:
    """A trained SB3 model's deterministic action on a batch of observations.

    ``model.predict`` sets every torch module's training mode and, for SAC, builds a
    ``torch.distributions.Normal`` (with its argument checks) at every call, only to take
    its mode: at the 1 ms env's 3000 decisions per evaluated design that was twice the
    time of the network itself. This sets the evaluation mode only when it is not set
    and, for a SAC actor, takes the mode directly: ``tanh(mean)``, what the mode of its
    squashed Gaussian returns (and that of its gSDE distribution, whose tanh bijector is
    then applied to the mean; without the bijector, the mean). Other policies call their
    own ``_predict``. The unscaling or clipping of the action is ``predict``'s.
    ``tests/agents/test_policies.py`` checks it equal to ``predict`` bit for bit.
    """

    def __init__(self, model, obs_normalizer=None):
        import torch
        from gymnasium import spaces
        from stable_baselines3.sac.policies import SACPolicy

        self._torch = torch
        self.policy = model.policy
        self._box = isinstance(self.policy.action_space, spaces.Box)
        self.obs_normalizer = obs_normalizer
        self._sac = isinstance(self.policy, SACPolicy)
        if self._sac:
            actor = self.policy.actor
            self._tanh = not actor.use_sde or actor.action_dist.bijector is not None

    def _mode(self, obs):
        if self._sac:
            mean, _, _ = self.policy.actor.get_action_dist_params(obs)
            return self._torch.tanh(mean) if self._tanh else mean
        return self.policy._predict(obs, deterministic=True)

    def __call__(self, obs):
        if self.obs_normalizer is not None:
            obs = self.obs_normalizer.normalize_obs(obs)
        p = self.policy
        if p.training:
            p.set_training_mode(False)
        obs_t, vectorized = p.obs_to_tensor(obs)
        with self._torch.no_grad():
            actions = self._mode(obs_t)
        actions = actions.cpu().numpy().reshape((-1, *p.action_space.shape))
        if self._box:
            if p.squash_output:
                actions = p.unscale_action(actions)
            else:
                actions = np.clip(actions, p.action_space.low, p.action_space.high)
        return actions if vectorized else actions.squeeze(axis=0)


class ConstantPolicy:
    """The same action for every row of the batch (float32)."""

    def __init__(self, action):
        self.action = np.asarray(action, np.float32).reshape(1, -1)

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        return np.repeat(self.action, len(obs), axis=0)

    def predict(self, obs, state=None, episode_start=None, deterministic=True):
        """SB3's interface: ``(actions, state)``."""
        return self(obs), None


class ScheduleTablePolicy:
    """A lookup-table controller of ``SemiActiveDamperCycle-v0``: at each decision, the load
    schedule of a table ``{frequency Hz: {"mean", "cos", "sin"}}`` (N) at the excitation
    frequency that the observation reports, played as the action that
    ``CycleBatch.action_for_schedule`` gives. It is open loop in the vibration (it reads the
    frequency only, as a gain schedule indexed by a tachometer would) and knows nothing of
    the context.

    ``interpolation``:
    - ``"nearest"`` (default): the schedule of the nearest table frequency (the lower one at
      a tie);
    - ``"linear"``: each coefficient interpolated linearly between the two nearest table
      frequencies, held at the end values outside them.
    The optimal schedules of neighbouring frequencies are often of different families (at the
    committed table's 23.7 and 23.8 Hz the mean load is 14.7 and 10.0 kN, the 2x term 0.2 and
    5.1 kN), and a blend of two local optima is neither of them. ``benchmarks/lookup_table.py``
    measures both on the evaluation grid and on a second one.

    ``env``: a per-cycle env (single or vector) of the physics the table was built in: its
    observation's frequency entry (``i_freq``, scaled to [-1, 1] over ``frequency_band``),
    its harmonics and its action scaling. The actions are float64 (n, 1 + 2 harmonics):
    the table's own values, not rounded to the action space's float32.
    """

    INTERPOLATIONS = ("nearest", "linear")

    def __init__(self, table: dict, env, interpolation: str = "nearest"):
        if interpolation not in self.INTERPOLATIONS:
            raise ValueError(f"interpolation={interpolation!r} must be one of {list(self.INTERPOLATIONS)}")
        self.interpolation = interpolation
        batch = env.batch
        self.i_freq = batch.i_freq
        self.band = tuple(float(x) for x in env.cfg.frequency_band)
        self.n_act = batch.n_act
        # the actions at the table's frequencies: the action is affine in the schedule, so
        # interpolating actions is interpolating the schedules' coefficients
        self.table = schedule_table(table, (self.n_act - 1) // 2, batch.action_for_schedule)
        self.frequencies, self.actions = self.table.frequencies, self.table.actions

    def frequency(self, obs) -> np.ndarray:
        """The excitation frequency (Hz) of each row of ``obs``, undoing the observation's scaling."""
        lo, hi = self.band
        x = np.asarray(obs, float).reshape(-1, np.shape(obs)[-1])[:, self.i_freq]
        return 0.5 * (x * (hi - lo) + hi + lo)

    def __call__(self, obs) -> np.ndarray:
        f = self.frequency(obs)
        if self.interpolation == "nearest":  # the lower frequency at a tie
            return self.table(f)
        return np.stack([np.interp(f, self.frequencies, self.actions[:, j]) for j in range(self.n_act)], axis=1)


def constant_policy(action) -> ConstantPolicy:
    """The same action at every decision and frequency."""
    return ConstantPolicy(action)
