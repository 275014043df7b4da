"""Native vector env of the per-cycle env: ``num_envs`` decisions in one batched pass."""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium import spaces

from .. import CYCLE_MAX_EPISODE_STEPS
from ..physics.params import check_real
from .actions import action_array
from .config import check_bool, make_config
from .cycle_batch import CONTROL_PERIOD, CycleBatch
from .per_cycle import (
    HARMONICS_ALLOWED,
    MIN_FREQUENCY,
    SemiActiveDamperCycleEnv,
    _allowed_values,
    check_reward_blades,
)
from .sim import split_infos
from .vector import _NO_LIMIT, BatchedVectorEnv, SB3VecEnv, _seeds

__all__ = ["DamperCycleVectorEnv", "SB3CycleVecEnv"]


class DamperCycleVectorEnv(BatchedVectorEnv):
    """``num_envs`` copies of ``SemiActiveDamperCycleEnv``, each decision of all of them in one
    compiled call for the physics (per context model) and one for the features.

    Equivalent to ``SyncVectorEnv`` of single envs with the same seeds (env ``i`` gets
    ``seed + i``) and Gymnasium's next-step autoreset: the step after an episode ends resets
    that sub-env (its reset's passive cycle included) and returns its first observation with
    reward 0. Sub-envs at different frequencies run cycles of different numbers of 1 ms
    steps; each runs its own whole cycle in every step. Takes the single env's keyword
    arguments plus ``num_envs`` and ``max_episode_steps`` (default 48, the registered limit).

    ``info`` is batched on axis 0, as ``SyncVectorEnv`` batches it, except the per-sample
    histories (``time_history`` ...): their rows differ in length across sub-envs, so they
    are (num_envs, longest cycle, ...) with NaN past each sub-env's ``info["cycle_steps"]``
    (``SyncVectorEnv`` of single envs fails on them when the lengths differ).
    """

    def __init__(self, num_envs: int = 1, max_episode_steps: int | None = CYCLE_MAX_EPISODE_STEPS,
                 render_mode: str | None = None, harmonics: int = 2, effort_weight: float = 0.0,
                 stress_weight: float = 0.0, level_normalized: bool = False, feedforward=None, reward_blades: str = "sum",
                 residual_scale: float = 1.0, residual_gain: bool = False, **kwargs: Any):
        checked = self._checked(num_envs, max_episode_steps, render_mode)
        if "control_period" in kwargs:
            raise TypeError("control_period is fixed at 1 ms in the per-cycle env; it is not an argument")
        harmonics = _allowed_values("harmonics", harmonics, HARMONICS_ALLOWED)
        effort_weight = check_real("effort_weight", effort_weight, 0.0, None, low_open=False)
        stress_weight = check_real("stress_weight", stress_weight, 0.0, None, low_open=False)
        level_normalized = check_bool("level_normalized", level_normalized)
        reward_blades = check_reward_blades(reward_blades)
        self.cfg = make_config(control_period=CONTROL_PERIOD, **kwargs)
        if kwargs.get("excitation_frequency") is not None:
            check_real("excitation_frequency", kwargs["excitation_frequency"], MIN_FREQUENCY, None, low_open=False)
        self.batch = CycleBatch(self.cfg, checked[0], harmonics, effort_weight, stress_weight, level_normalized,
                                feedforward, reward_blades, residual_scale, residual_gain)
        self.sim = self.batch.sim
        self.harmonics = harmonics
        self._setup(*checked, spaces.Box(-1.0, 1.0, shape=(self.batch.n_agent,), dtype=np.float32), self.batch.space)
        self._all = np.arange(self.num_envs)

    # ------------------------------------------------------------------- resets
    def _begin(self, i: int, seed=None, options=None) -> None:
        """Sub-env ``i``'s reset draws (the single env's, in its order) and its new clock; its
        reset's cycle is played by the caller, with the others'."""
        freq, start, _, ctx = self._draw(i, seed, options)  # the phase draw is unused here, as in the single env
        freq = check_real("excitation_frequency", freq, MIN_FREQUENCY, None, low_open=False)
        self.batch.begin(i, freq, start, ctx)

    def _play_resets(self, rows: np.ndarray) -> None:
        """The reset's cycle (the passive load) of the sub-envs ``rows``, with zero reward terms."""
        b = self.batch
        b.play(b.prev[rows], rows)
        b.vibration[rows] = b.effort[rows] = b.stress[rows] = 0.0

    def reset_index(self, i: int, seed=None, options=None) -> None:
        """Reset sub-env ``i`` alone (used by the SB3 adapter's ``env_method``)."""
        self._begin(i, seed, options)
        self._play_resets(np.array([i]))

    def reset_many(self, seeds, options) -> None:
        """Reset every sub-env, ``seeds[i]`` and ``options[i]`` each (None: its own stream, no
        options), and play all the resets' cycles at once."""
        for i in range(self.num_envs):
            self._begin(i, seeds[i], options[i])
        self._play_resets(self._all)

    def reset_where(self, done: np.ndarray) -> None:
        """Auto-reset: reset each sub-env where ``done``, with its own RNG stream."""
        rows = np.flatnonzero(done)
        for i in rows:
            self._begin(int(i))
        self._play_resets(rows)

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed if isinstance(seed, (int, np.integer)) else None)
        self.reset_many(_seeds(seed, self.num_envs), [options] * self.num_envs)
        self._autoreset[:] = False
        return self.observe(), self.batch.batch_info()

    # -------------------------------------------------------------------- steps
    def _actions(self, actions) -> np.ndarray:
        n, k = self.num_envs, self.batch.n_agent
        a = action_array(actions, n * k, ((n, k),), f"a finite real int/float array of shape ({n}, {k}); clipped to [-1, 1]")
        return a.reshape(n, k)

    def step(self, actions):
        b = self.batch
        done = self._autoreset
        rows = self._all
        a = b.agent_actions(self._actions(actions), rows)
        if done.any():  # Gymnasium's next-step autoreset: these sub-envs reset instead
            for i in np.flatnonzero(done):
                self._begin(int(i))
            a = a.copy()
            a[done] = b.prev[done]  # the passive load of the reset's cycle
        b.play(a, rows)
        if done.any():
            b.vibration[done] = b.effort[done] = b.stress[done] = 0.0
        self._elapsed[~done] += 1
        limit = _NO_LIMIT if self.max_episode_steps is None else self.max_episode_steps
        truncated = (self._elapsed >= limit) & ~done
        terminated = np.zeros(self.num_envs, dtype=bool)
        self._autoreset = terminated | truncated
        return self.observe(), self.rewards(), terminated, truncated, b.batch_info()

    def rewards(self) -> np.ndarray:
        b = self.batch
        return b.vibration + b.effort + b.stress

    def observe(self) -> np.ndarray:
        return self.batch.obs.copy()

    # ------------------------------------------------------- the SB3 adapter's
    def sb3_step(self, actions, limits):
        """Every sub-env one decision, for ``SB3VecEnv``: (reward, truncated, per-env infos)."""
        self.batch.play(self.batch.agent_actions(self._actions(actions), self._all), self._all)
        self._elapsed += 1
        return self.rewards(), self._elapsed >= limits, self.sb3_infos()

    def sb3_infos(self) -> list[dict]:
        """Per-env info dicts of the last decision, each the single env's (histories of its own length)."""
        b = self.batch
        return [b.trim(info, i) for i, info in enumerate(split_infos(b.batch_info(), self.num_envs))]


class SB3CycleVecEnv(SB3VecEnv):
    """Stable-Baselines3 ``VecEnv`` over ``DamperCycleVectorEnv``: the conventions and helpers of
    ``SB3VecEnv`` (the 1 ms env's adapter), with the per-cycle env's arguments; each step's
    info of a sub-env is the single per-cycle env's."""

    vector_class = DamperCycleVectorEnv
    single_class = SemiActiveDamperCycleEnv
