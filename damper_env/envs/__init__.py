"""Gymnasium layer: the semi-active damper env, its native vector env and an SB3 adapter."""

from .semi_active import SemiActiveDamperEnv
from .vector import DamperVectorEnv, SB3VecEnv

__all__ = ["SemiActiveDamperEnv", "DamperVectorEnv", "SB3VecEnv"]
