"""Gymnasium layer: the semi-active damper env, its native vector env and an SB3 adapter.

One job per module: ``config`` (constants, argument checks, ``EnvConfig``, reset options),
``actions`` (action checks, action <-> load), ``sim`` (the batched ``DamperSim``, the
observation, the reward and the info), ``semi_active`` (the 1 ms env), ``cycle`` (the per-cycle env's clock, reference loop and
features), ``cycle_batch`` (the per-cycle simulation of a batch of envs), ``per_cycle`` (the per-cycle
env), ``vector`` and ``cycle_vector`` (the native vector envs and their SB3 adapters over one
batch step), ``render``.
"""

from .cycle_vector import DamperCycleVectorEnv, SB3CycleVecEnv
from .per_cycle import SemiActiveDamperCycleEnv
from .semi_active import SemiActiveDamperEnv
from .vector import DamperVectorEnv, SB3VecEnv

__all__ = ["SemiActiveDamperEnv", "DamperVectorEnv", "SB3VecEnv", "SemiActiveDamperCycleEnv", "DamperCycleVectorEnv",
           "SB3CycleVecEnv"]
