"""Deprecated path: the per-cycle runner is ``agents.evaluation.rollouts`` (``RUNNERS``), the
policies ``agents.policies``; these names stay importable from here."""

from .evaluation.rollouts import evaluate_cycle_policy
from .policies import constant_policy, sb3_policy

__all__ = ["evaluate_cycle_policy", "sb3_policy", "constant_policy"]
