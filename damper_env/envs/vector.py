"""Native vector env (one batched physics pass for N envs) and an SB3 VecEnv adapter."""

from __future__ import annotations

import copy
from typing import Any

import numpy as np
from gymnasium import spaces
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from .. import MAX_EPISODE_STEPS
from .actions import batch_actions
from .config import RESET_OPTIONS, _reset_options, check_bool, draw_context, make_config
from .render import draw_frames
from .semi_active import SemiActiveDamperEnv
from .sim import DamperSim, obs_space, split_infos

__all__ = ["BatchedVectorEnv", "DamperVectorEnv", "SB3VecEnv", "DEFAULT_MAX_EPISODE_STEPS"]

#: the registered episode length (``damper_env.MAX_EPISODE_STEPS``), the vector env's default
DEFAULT_MAX_EPISODE_STEPS = MAX_EPISODE_STEPS
#: an episode length that never ends an episode (``max_episode_steps=None``)
_NO_LIMIT = np.iinfo(np.int64).max


def check_max_episode_steps(value) -> int | None:
    """``max_episode_steps`` as an int, or None (no time limit); ``ValueError`` naming it otherwise.

    A bool is refused: ``True`` is an int to Python, but not a step count.
    """
    if value is None:
        return None
    if isinstance(value, (bool, np.bool_)):
        raise ValueError(f"max_episode_steps={value!r} is a bool, not a step count; it must be a positive integer "
                         "or None")
    if not isinstance(value, (int, np.integer)) or value < 1:
        raise ValueError(f"max_episode_steps={value!r} must be a positive integer or None")
    return int(value)


def _seeds(seed, n: int):
    if seed is None:
        return [None] * n
    if isinstance(seed, (int, np.integer)):
        return [int(seed) + i for i in range(n)]
    seeds = list(seed)
    if len(seeds) != n:
        raise ValueError(f"seed list has {len(seeds)} entries; expected num_envs={n}")
    return seeds


class BatchedVectorEnv(VectorEnv):
    """What the native vector envs share (``DamperVectorEnv``, ``DamperCycleVectorEnv``): the
    checks of ``num_envs``, ``max_episode_steps`` and ``render_mode``, the batched spaces, one
    RNG stream and step counter per sub-env, the reset draws and the frames."""

    metadata = {"autoreset_mode": AutoresetMode.NEXT_STEP, "render_modes": ["rgb_array"]}

    @staticmethod
    def _checked(num_envs, max_episode_steps, render_mode) -> tuple:
        if isinstance(num_envs, bool) or not isinstance(num_envs, (int, np.integer)) or num_envs < 1:
            raise ValueError(f"num_envs={num_envs!r} must be an integer >= 1")
        max_episode_steps = check_max_episode_steps(max_episode_steps)
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode={render_mode!r} must be 'rgb_array' or None for the vector env")
        return int(num_envs), max_episode_steps, render_mode

    def _setup(self, num_envs: int, max_episode_steps, render_mode, single_action_space, single_observation_space):
        """The shared state, once ``self.cfg`` and ``self.sim`` exist."""
        self.num_envs, self.max_episode_steps, self.render_mode = num_envs, max_episode_steps, render_mode
        self.single_action_space = single_action_space
        self.single_observation_space = single_observation_space
        self.action_space = batch_space(single_action_space, num_envs)
        self.observation_space = batch_space(single_observation_space, num_envs)
        self.frequency_band = self.cfg.frequency_band
        self._rngs = [seeding.np_random(None)[0] for _ in range(num_envs)]
        self._elapsed = np.zeros(num_envs, dtype=np.int64)
        self._autoreset = np.zeros(num_envs, dtype=bool)

    @property
    def model(self):
        return self.sim.model

    def _draw(self, i: int, seed=None, options=None) -> tuple:
        """Sub-env ``i``'s reset draws, in the single envs' order: (frequency, start, phase, context)."""
        if seed is not None:
            self._rngs[i], _ = seeding.np_random(seed)
        rng = self._rngs[i]
        freq, start = _reset_options(self.cfg, options, rng)
        phase0 = float(rng.uniform(0.0, 2 * np.pi))
        self._elapsed[i] = 0
        return freq, start, phase0, draw_context(self.cfg, options, rng)

    def draw_resets(self, seed=None) -> None:
        """The RNG side of ``reset(seed=seed)`` alone: each sub-env's stream seeded (``seed + i``)
        and its reset draws made, its physics left as it is. For a caller that resets every
        sub-env again (``reset_index``, e.g. at a frequency of its own) and wants the streams,
        and so the numbers, of a full reset followed by those resets, without the first
        reset's physics (its warm-ups)."""
        for i, s in enumerate(_seeds(seed, self.num_envs)):
            self._draw(i, s)

    def render(self):
        if self.render_mode != "rgb_array":
            return None
        return tuple(draw_frames(self.sim, range(self.num_envs)))


class DamperVectorEnv(BatchedVectorEnv):
    """``num_envs`` copies of ``SemiActiveDamperEnv`` stepped in one batched physics call.

    Equivalent to ``SyncVectorEnv`` of single envs with the same seeds (env ``i`` gets
    ``seed + i``) and Gymnasium's next-step autoreset: the step after an episode ends
    resets that sub-env and returns its first observation with reward 0. Takes the same
    keyword arguments as the single env plus ``num_envs`` and ``max_episode_steps``.
    """

    def __init__(self, num_envs: int = 1, max_episode_steps: int | None = DEFAULT_MAX_EPISODE_STEPS,
                 render_mode: str | None = None, **kwargs: Any):
        checked = self._checked(num_envs, max_episode_steps, render_mode)
        self.cfg = make_config(**kwargs)
        self.sim = DamperSim(self.cfg, checked[0])
        self._setup(*checked, spaces.Box(-1.0, 1.0, shape=(1,), dtype=np.float32),
                    obs_space(self.cfg.privileged, self.cfg.contexts if self.cfg.observe_context else None))

    def reset_index(self, i: int, seed=None, options=None):
        """Reset sub-env ``i`` (used by autoreset and by the SB3 adapter)."""
        freq, start, phase0, ctx = self._draw(i, seed, options)
        if ctx is not None:
            self.sim.set_context(i, ctx)
        self.sim.reset_index(i, freq, phase0, start)

    def reset(self, *, seed=None, options=None):
        # Gymnasium's base class takes only an int; list seeds are handled per sub-env below
        super().reset(seed=seed if isinstance(seed, (int, np.integer)) else None)
        for i, s in enumerate(_seeds(seed, self.num_envs)):
            self.reset_index(i, s, options)
        self._autoreset[:] = False
        obs = self.sim.observation()
        return obs, self.sim.reset_infos()

    def step(self, actions):
        limit = _NO_LIMIT if self.max_episode_steps is None else self.max_episode_steps
        msq, reward, vib, eff, truncated = self.step_batch(actions, limit)
        # Gymnasium's next-step autoreset: an episode that ended at the last step is reset now
        # and reports a zero reward
        done = self._autoreset
        if done.any():
            self.reset_where(done)
            for arr in (reward, vib, eff, msq):
                arr[done] = 0.0
        terminated = np.zeros(self.num_envs, dtype=bool)
        truncated &= ~done
        self._autoreset = terminated | truncated
        obs = self.sim.observation()
        return obs, reward, terminated, truncated, self.sim.infos(msq, reward_vibration=vib, reward_effort=eff)

    # the batch step under both ``step`` and ``SB3VecEnv.step_wait`` -------------------
    def step_batch(self, actions, limits):
        """Advance every sub-env one control period: (tip measures (n, 4), reward, vibration
        and effort terms (n,), truncated (n,): the episode has run ``limits`` steps)."""
        a = batch_actions(actions, self.num_envs)
        sim = self.sim
        msq = sim.step(a)
        reward, vib, eff = sim.rewards(msq, a)
        sim.last_action[:] = a
        self._elapsed += 1
        return msq, reward, vib, eff, self._elapsed >= limits

    def reset_where(self, done: np.ndarray) -> None:
        """Auto-reset: reset each sub-env where ``done``, with its own RNG stream."""
        for i in np.flatnonzero(done):
            self.reset_index(int(i))

    # what ``SB3VecEnv`` calls (``DamperCycleVectorEnv`` has the same) ----------------
    def reset_many(self, seeds, options) -> None:
        """Reset every sub-env, ``seeds[i]`` and ``options[i]`` each."""
        for i in range(self.num_envs):
            self.reset_index(i, seeds[i], options[i])

    def observe(self) -> np.ndarray:
        return self.sim.observation()

    def sb3_step(self, actions, limits):
        """Every sub-env one step, for ``SB3VecEnv``: (reward, truncated, per-env infos)."""
        msq, reward, vib, eff, trunc = self.step_batch(actions, limits)
        return reward, trunc, split_infos(self.sim.infos(msq, reward_vibration=vib, reward_effort=eff), self.num_envs)

    def sb3_infos(self) -> list[dict]:
        """Per-env info dicts of sub-envs just reset (zero tip measures and reward terms)."""
        return split_infos(self.sim.reset_infos(), self.num_envs)



try:  # the SB3 adapter is optional at import time
    from stable_baselines3.common.vec_env.base_vec_env import VecEnv as _SB3VecEnv
except ImportError:  # pragma: no cover
    _SB3VecEnv = object


#: attributes the adapter keeps per sub-env: ``get_attr``/``set_attr`` honour ``indices``
PER_ENV_ATTRS = ("max_episode_steps", "np_random")
#: methods of ``DamperVectorEnv`` whose first argument is a sub-env index
INDEX_METHODS = ("reset_index",)


class SB3VecEnv(_SB3VecEnv):
    """Stable-Baselines3 ``VecEnv`` over the batched physics of ``DamperVectorEnv``.

    SB3 does not consume a Gymnasium ``VectorEnv``; this adapter follows SB3's own
    conventions, as its ``DummyVecEnv`` of single envs does: a sub-env that ends is reset at
    once, its last observation goes into ``info["terminal_observation"]``,
    ``info["TimeLimit.truncated"]`` marks a time-limit end, each step's info of a sub-env
    carries the same keys as the single env's (time, tips, forces, loads, energy, reward
    terms), seeds (``seed`` or ``seed()``) and ``set_options`` are used at the next
    ``reset()`` only. ``reseed_on_reset=True`` reseeds with ``seed`` at every ``reset()`` so
    that an evaluation env replays the same episodes. ``render_mode="rgb_array"`` makes
    ``get_images()`` return one frame per sub-env and ``render()`` their tiling (so SB3's
    ``VecVideoRecorder`` works; ``render()`` without it warns and returns None, as in SB3,
    while ``get_images()`` draws the frames in any mode). Other keyword arguments are those of ``DamperVectorEnv``.

    All sub-envs share one batched ``DamperVectorEnv`` (``self.venv``), so the helpers
    differ from ``DummyVecEnv`` where a per-env object does not exist:

    * ``get_attr(name, indices)``: ``max_episode_steps`` and ``np_random`` are per sub-env;
      any other attribute is read from the shared ``DamperVectorEnv``, the same value for
      each index. Unknown names raise ``AttributeError``, as in ``DummyVecEnv``.
    * ``set_attr(name, value, indices)``: ``max_episode_steps`` is set for the given
      sub-envs only; any other attribute is shared and can only be set for all sub-envs
      (``indices=None`` or every index), else ``ValueError``.
    * ``env_method(name, *args, indices, **kwargs)``: ``reset`` (seed, options) resets each
      given sub-env and returns its ``(obs, info)``, like the single env's; ``render``
      returns each given sub-env's frame; a method that takes a sub-env index
      (``reset_index``) is called once per index as ``method(i, *args, **kwargs)``; any other
      method of the shared env is called once, for all indices only, and its result is
      returned for each index.
    """

    #: the batched env under the adapter, and the single env whose conventions it keeps
    vector_class = DamperVectorEnv
    single_class = SemiActiveDamperEnv

    def __init__(self, num_envs: int = 1, seed: int | None = None, reseed_on_reset: bool = False,
                 render_mode: str | None = None, **kwargs: Any):
        reseed_on_reset = check_bool("reseed_on_reset", reseed_on_reset)
        if seed is not None and (isinstance(seed, (bool, np.bool_)) or not isinstance(seed, (int, np.integer))):
            raise TypeError(f"seed={seed!r} must be an integer or None")
        self.venv = self.vector_class(num_envs=num_envs, render_mode=render_mode, **kwargs)
        self._limits = np.full(self.venv.num_envs, _NO_LIMIT, dtype=np.int64)
        if self.venv.max_episode_steps is not None:
            self._limits[:] = self.venv.max_episode_steps
        # SB3's base class reads render_mode through get_attr
        super().__init__(self.venv.num_envs, self.venv.single_observation_space, self.venv.single_action_space)
        self.metadata = {**self.metadata, "render_fps": self.single_class.metadata["render_fps"]}
        self._seed = seed
        # an evaluation env replays the same episodes (frequencies, phases) at every reset
        self._fixed_seed = seed if reseed_on_reset else None
        self._actions = None

    # SB3 API -----------------------------------------------------------------------
    def reset(self):
        v = self.venv
        seeds = _seeds(self._seed, self.num_envs)
        v.reset_many(seeds, [o or None for o in self._options])
        self._seed = self._fixed_seed  # seed once, as SB3's DummyVecEnv does, unless fixed
        self._reset_options()  # options too are used once, as in DummyVecEnv
        self.reset_infos = v.sb3_infos()
        return v.observe()

    def seed(self, seed: int | None = None):
        self._seed = seed
        return _seeds(seed, self.num_envs)

    def set_options(self, options: list[dict] | dict | None = None) -> None:
        """Options for the next ``reset()`` only (one dict for all, or one per sub-env), as in SB3."""
        if options is None or isinstance(options, dict):
            opts = [options or {}] * self.num_envs
        elif isinstance(options, (list, tuple)) and len(options) == self.num_envs:
            opts = list(options)
        else:
            raise ValueError(
                f"options={options!r} must be None, a dict, or a list of {self.num_envs} dicts (one per sub-env)"
            )
        for i, o in enumerate(opts):
            if o is not None and not isinstance(o, dict):
                raise TypeError(f"options[{i}]={o!r} must be a dict or None")
            unknown = set(o or {}) - set(RESET_OPTIONS)
            if unknown:
                raise TypeError(f"unknown reset option(s) {sorted(unknown)} in options[{i}]; known: {list(RESET_OPTIONS)}")
        self._options = [copy.deepcopy(dict(o or {})) for o in opts]

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = actions

    def step_wait(self):
        v = self.venv
        n = self.num_envs
        reward, trunc, infos = v.sb3_step(self._actions, self._limits)
        obs = v.observe()
        for i in range(n):
            infos[i]["TimeLimit.truncated"] = bool(trunc[i])
        if trunc.any():
            # SB3's convention: a sub-env that ends is reset at once, its last observation kept
            for i in np.flatnonzero(trunc):
                infos[int(i)]["terminal_observation"] = obs[int(i)].copy()
            v.reset_where(trunc)
            obs = v.observe()
            fresh = v.sb3_infos()
            for i in np.flatnonzero(trunc):
                self.reset_infos[int(i)] = fresh[int(i)]
        return obs, reward.astype(np.float32), trunc.copy(), infos

    def close(self) -> None:
        self.venv.close()

    def get_images(self):
        """One rgb frame per sub-env. Drawn whatever the render_mode (``DummyVecEnv`` returns
        Nones without ``rgb_array``); ``render()`` follows SB3 and needs ``render_mode="rgb_array"``."""
        return draw_frames(self.venv.sim, range(self.num_envs))

    def get_attr(self, attr_name, indices=None):
        idx = self._idx(indices)
        if attr_name == "max_episode_steps":
            return [None if self._limits[i] == _NO_LIMIT else int(self._limits[i]) for i in idx]
        if attr_name == "np_random":
            return [self.venv._rngs[i] for i in idx]
        value = getattr(self.venv, attr_name)
        return [value for _ in idx]

    def set_attr(self, attr_name, value, indices=None) -> None:
        idx = self._idx(indices)
        if attr_name == "max_episode_steps":
            value = check_max_episode_steps(value)
            self._limits[idx] = _NO_LIMIT if value is None else value
            if len(set(self._limits.tolist())) == 1:  # keep the shared env's value in step
                self.venv.max_episode_steps = value
            return
        if attr_name == "np_random":
            for i in idx:
                self.venv._rngs[i] = value
            return
        self._all_indices(idx, f"set_attr({attr_name!r}, ..., indices={indices!r})", attr_name)
        setattr(self.venv, attr_name, value)

    def env_method(self, method_name, *method_args, indices=None, **method_kwargs):
        idx = self._idx(indices)
        v = self.venv
        if method_name == "reset":
            out = []
            for i in idx:
                v.reset_index(i, *method_args, **method_kwargs)
                out.append((v.observe()[i], v.sb3_infos()[i]))
            return out
        if method_name == "render":
            if method_args or method_kwargs:
                raise TypeError("env_method('render') takes no arguments")
            if self.render_mode != "rgb_array":
                return [None for _ in idx]
            return draw_frames(v.sim, idx)
        method = getattr(v, method_name)
        if method_name in INDEX_METHODS:
            return [method(i, *method_args, **method_kwargs) for i in idx]
        self._all_indices(idx, f"env_method({method_name!r}, indices={indices!r})", method_name)
        result = method(*method_args, **method_kwargs)
        return [result for _ in idx]

    def env_is_wrapped(self, wrapper_class, indices=None):
        return [False for _ in self._idx(indices)]

    def _idx(self, indices) -> list[int]:
        if indices is None:
            return list(range(self.num_envs))
        raw = [indices] if isinstance(indices, (int, np.integer)) else list(indices)
        out = []
        for i in raw:
            if isinstance(i, (bool, np.bool_)) or not isinstance(i, (int, np.integer)) or not -self.num_envs <= i < self.num_envs:
                raise IndexError(f"indices={indices!r}: each index must be an integer in [0, {self.num_envs})")
            out.append(int(i) % self.num_envs)
        return out

    def _all_indices(self, idx: list[int], call: str, name: str) -> None:
        if sorted(set(idx)) != list(range(self.num_envs)):
            raise ValueError(
                f"{call}: {name!r} belongs to the one DamperVectorEnv that all {self.num_envs} sub-envs share, "
                f"so it can be set or called for all sub-envs only (indices=None); per-sub-env attributes: "
                f"{list(PER_ENV_ATTRS)}, per-sub-env methods: {['reset', 'render', *INDEX_METHODS]}"
            )
