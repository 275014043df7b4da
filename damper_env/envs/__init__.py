"""Gymnasium layer: the semi-active damper env, its native vector env and an SB3 adapter.

One job per module: ``config`` (constants, argument checks, ``EnvConfig``, reset options),
``actions`` (action checks, action <-> load), ``sim`` (the batched ``DamperSim``, the
observation, the reward and the info), ``semi_active`` (the 1 ms env), ``cycle`` and
``per_cycle`` (the per-cycle env's inner loop and the env), ``vector`` (the native vector
env and the SB3 adapter over one batch step), ``render``.
"""

from .semi_active import SemiActiveDamperEnv
from .vector import DamperVectorEnv, SB3VecEnv

__all__ = ["SemiActiveDamperEnv", "DamperVectorEnv", "SB3VecEnv"]
