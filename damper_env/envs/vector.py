"""Native vector env (one batched physics pass for N envs) and an SB3 VecEnv adapter."""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium import spaces
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from .semi_active import DamperSim, _check_action, _obs_space, _reset_options, make_config

__all__ = ["DamperVectorEnv", "SB3VecEnv", "DEFAULT_MAX_EPISODE_STEPS"]

DEFAULT_MAX_EPISODE_STEPS = 2000


def _seeds(seed, n: int):
    if seed is None:
        return [None] * n
    if isinstance(seed, (int, np.integer)):
        return [int(seed) + i for i in range(n)]
    seeds = list(seed)
    if len(seeds) != n:
        raise ValueError(f"seed list has {len(seeds)} entries; expected num_envs={n}")
    return seeds


class DamperVectorEnv(VectorEnv):
    """``num_envs`` copies of ``SemiActiveDamperEnv`` stepped in one batched physics call.

    Equivalent to ``SyncVectorEnv`` of single envs with the same seeds (env ``i`` gets
    ``seed + i``) and Gymnasium's next-step autoreset: the step after an episode ends
    resets that sub-env and returns its first observation with reward 0. Takes the same
    keyword arguments as the single env plus ``num_envs`` and ``max_episode_steps``.
    """

    metadata = {"autoreset_mode": AutoresetMode.NEXT_STEP, "render_modes": ["rgb_array"]}

    def __init__(self, num_envs: int = 1, max_episode_steps: int | None = DEFAULT_MAX_EPISODE_STEPS,
                 render_mode: str | None = None, **kwargs: Any):
        if isinstance(num_envs, bool) or not isinstance(num_envs, (int, np.integer)) or num_envs < 1:
            raise ValueError(f"num_envs={num_envs!r} must be an integer >= 1")
        if max_episode_steps is not None and (not isinstance(max_episode_steps, (int, np.integer)) or max_episode_steps < 1):
            raise ValueError(f"max_episode_steps={max_episode_steps!r} must be a positive integer or None")
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode={render_mode!r} must be 'rgb_array' or None for the vector env")
        self.cfg = make_config(**kwargs)
        self.num_envs = int(num_envs)
        self.max_episode_steps = max_episode_steps
        self.render_mode = render_mode
        self.sim = DamperSim(self.cfg, self.num_envs)
        self.single_action_space = spaces.Box(-1.0, 1.0, shape=(1,), dtype=np.float32)
        self.single_observation_space = _obs_space(self.cfg.privileged)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.frequency_band = self.cfg.frequency_band
        self._rngs = [seeding.np_random(None)[0] for _ in range(self.num_envs)]
        self._elapsed = np.zeros(self.num_envs, dtype=np.int64)
        self._autoreset = np.zeros(self.num_envs, dtype=bool)

    @property
    def model(self):
        return self.sim.model

    def reset_index(self, i: int, seed=None, options=None):
        """Reset sub-env ``i`` (used by autoreset and by the SB3 adapter)."""
        if seed is not None:
            self._rngs[i], _ = seeding.np_random(seed)
        rng = self._rngs[i]
        freq, start = _reset_options(self.cfg, options, rng)
        phase0 = float(rng.uniform(0.0, 2 * np.pi))
        self.sim.reset_index(i, freq, phase0, start)
        self._elapsed[i] = 0

    def reset(self, *, seed=None, options=None):
        # Gymnasium's base class takes only an int; list seeds are handled per sub-env below
        super().reset(seed=seed if isinstance(seed, (int, np.integer)) else None)
        for i, s in enumerate(_seeds(seed, self.num_envs)):
            self.reset_index(i, s, options)
        self._autoreset[:] = False
        obs = self.sim.observation()
        return obs, self._infos(np.zeros((self.num_envs, 4)), np.zeros(self.num_envs), np.zeros(self.num_envs))

    def step(self, actions):
        a = _check_action(actions, self.num_envs)
        msq = self.sim.step(a)
        reward, vib, eff = self.sim.rewards(msq, a)
        self.sim.last_action[:] = a
        self._elapsed += 1
        if self._autoreset.any():
            for i in np.flatnonzero(self._autoreset):
                self.reset_index(int(i))
            reward[self._autoreset] = 0.0
            vib[self._autoreset] = 0.0
            eff[self._autoreset] = 0.0
            msq[self._autoreset] = 0.0
        terminated = np.zeros(self.num_envs, dtype=bool)
        if self.max_episode_steps is None:
            truncated = np.zeros(self.num_envs, dtype=bool)
        else:
            truncated = self._elapsed >= self.max_episode_steps
        truncated &= ~self._autoreset
        self._autoreset = terminated | truncated
        obs = self.sim.observation()
        return obs, reward, terminated, truncated, self._infos(msq, vib, eff)


    def _infos(self, msq, vib, eff) -> dict:
        m = self.sim.meas
        return {
            "time": m[:, 18].copy(),
            "tip_displacement": m[:, 19:21].copy(),
            "tip_dynamic": m[:, 2:4].copy(),
            "normal_force": m[:, 7:9].copy(),
            "friction_force": m[:, 9:11].copy(),
            "radial_load": m[:, 4].copy(),
            "actuator_command": self.sim.command + self.sim.f_c,
            "excitation_frequency": self.sim.frequency.copy(),
            "actuator_work": m[:, 22].copy(),
            "mean_square_tip": msq[:, :2].copy(),
            "tip_amplitude_sq": msq[:, 2:].copy(),
            "energy": {
                "input": m[:, 13].copy(),
                "friction": m[:, 14:16].copy(),
                "material": m[:, 16].copy(),
                "stored": m[:, 17].copy(),
            },
            "reward_vibration": vib.copy(),
            "reward_effort": eff.copy(),
        }

    def render(self):
        if self.render_mode != "rgb_array":
            return None
        from .render import draw_frame

        return tuple(draw_frame(self.sim, i) for i in range(self.num_envs))


try:  # the SB3 adapter is optional at import time
    from stable_baselines3.common.vec_env.base_vec_env import VecEnv as _SB3VecEnv
except ImportError:  # pragma: no cover
    _SB3VecEnv = object


class SB3VecEnv(_SB3VecEnv):
    """Stable-Baselines3 ``VecEnv`` over the batched physics of ``DamperVectorEnv``.

    SB3 does not consume a Gymnasium ``VectorEnv``; this adapter follows SB3's own
    conventions: a sub-env that ends is reset at once, its last observation goes into
    ``info["terminal_observation"]``, and ``info["TimeLimit.truncated"]`` marks a time-limit
    end. ``reseed_on_reset=True`` reseeds with ``seed`` at every ``reset()`` so that an
    evaluation env replays the same episodes. Other keyword arguments are those of
    ``DamperVectorEnv``.
    """

    def __init__(self, num_envs: int = 1, seed: int | None = None, reseed_on_reset: bool = False, **kwargs: Any):
        self.venv = DamperVectorEnv(num_envs=num_envs, **kwargs)
        super().__init__(num_envs, self.venv.single_observation_space, self.venv.single_action_space)
        self._seed = seed
        # an evaluation env replays the same episodes (frequencies, phases) at every reset
        self._fixed_seed = seed if reseed_on_reset else None
        self._actions = None
        self.render_mode = None

    # SB3 API -----------------------------------------------------------------------
    def reset(self):
        seeds = _seeds(self._seed, self.num_envs)
        for i, s in enumerate(seeds):
            self.venv.reset_index(i, s if s is not None else None)
        self._seed = self._fixed_seed  # seed once, as SB3's DummyVecEnv does, unless fixed
        self.reset_infos = [{} for _ in range(self.num_envs)]
        return self.venv.sim.observation()

    def seed(self, seed: int | None = None):
        self._seed = seed
        return _seeds(seed, self.num_envs)

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = actions

    def step_wait(self):
        v = self.venv
        a = _check_action(self._actions, self.num_envs)
        msq = v.sim.step(a)
        reward, vib, eff = v.sim.rewards(msq, a)
        v.sim.last_action[:] = a
        v._elapsed += 1
        obs = v.sim.observation()
        trunc = v._elapsed >= v.max_episode_steps if v.max_episode_steps else np.zeros(self.num_envs, bool)
        infos = [
            {"reward_vibration": float(vib[i]), "reward_effort": float(eff[i]),
             "excitation_frequency": float(v.sim.frequency[i])}
            for i in range(self.num_envs)
        ]
        for i in np.flatnonzero(trunc):
            infos[i]["terminal_observation"] = obs[i].copy()
            infos[i]["TimeLimit.truncated"] = True
            v.reset_index(int(i))
        if trunc.any():
            obs = v.sim.observation()
        return obs, reward.astype(np.float32), trunc.copy(), infos

    def close(self) -> None:
        pass

    def get_attr(self, attr_name, indices=None):
        return [getattr(self.venv, attr_name) for _ in self._idx(indices)]

    def set_attr(self, attr_name, value, indices=None) -> None:
        setattr(self.venv, attr_name, value)

    def env_method(self, method_name, *args, indices=None, **kwargs):
        return [getattr(self.venv, method_name)(*args, **kwargs) for _ in self._idx(indices)]

    def env_is_wrapped(self, wrapper_class, indices=None):
        return [False for _ in self._idx(indices)]

    def get_images(self):
        from .render import draw_frame

        return [draw_frame(self.venv.sim, i) for i in range(self.num_envs)]

    def _idx(self, indices):
        if indices is None:
            return range(self.num_envs)
        if isinstance(indices, int):
            return [indices]
        return indices
