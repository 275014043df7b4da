"""Actions: the checks of the envs' actions and the map between an action and the load it commands."""

from __future__ import annotations

import math

import numpy as np

__all__ = ["load_for_action", "action_for_load", "scalar_action", "action_array", "batch_actions"]


def load_for_action(action, max_load: float):
    """Total radial load (N) that an action in [-1, 1] commands: (a + 1) / 2 * max_load."""
    return 0.5 * (action + 1.0) * max_load


def action_for_load(load, max_load: float):
    """The action that commands the total radial load ``load`` (N): 2 load / max_load - 1."""
    return 2.0 * load / max_load - 1.0


_SCALAR_ALLOWED = ("a finite real number (Python or numpy int/float) or a real int/float array with "
                   "one element, any shape ((), (1,), (1, 1), ...); values outside [-1, 1] are clipped")


def scalar_action(action) -> float:
    """The single env's action as a finite float, or ``TypeError``/``ValueError`` naming it.

    Accepted: a real number or a real (int or float dtype) array of size 1. Refused: strings,
    bools (a bool is not a load command), complex numbers, dicts, other objects, NaN and inf.
    """
    if isinstance(action, np.ndarray):
        if action.size != 1 or action.dtype.kind not in "fiu":
            if action.dtype.kind not in "fiu":
                raise TypeError(f"action={action!r} has dtype {action.dtype}; allowed: {_SCALAR_ALLOWED}")
            raise ValueError(f"action={action!r} has shape {action.shape}; allowed: {_SCALAR_ALLOWED}")
        a = float(action.item())
    elif isinstance(action, (float, int, np.floating, np.integer)) and not isinstance(action, (bool, np.bool_)):
        a = float(action)
    elif isinstance(action, (list, tuple)):
        return scalar_action(np.asarray(action))
    else:
        raise TypeError(f"action={action!r} is a {type(action).__name__}; allowed: {_SCALAR_ALLOWED}")
    if not math.isfinite(a):
        raise ValueError(f"action={action!r} is not finite; allowed: {_SCALAR_ALLOWED}")
    return a


def action_array(action, n: int, shapes: tuple | None, allowed: str) -> np.ndarray:
    """``n`` actions as a clipped float64 (n,) array; ``TypeError``/``ValueError`` naming ``action``.

    Accepted: a real (int or float dtype) array or nested list of ``n`` elements, of one of
    ``shapes`` (any shape if None); ``allowed`` says so in the errors. Refused: strings, bools,
    complex numbers, dicts, other objects, NaN and inf.
    """
    if isinstance(action, (str, bytes, dict)) or action is None:
        raise TypeError(f"action={action!r} is a {type(action).__name__}; allowed: {allowed}")
    a = action if isinstance(action, np.ndarray) else np.asarray(action)
    if a.dtype.kind not in "fiu":
        raise TypeError(f"action={action!r} has dtype {a.dtype}; allowed: {allowed}")
    if a.size != n or (shapes is not None and a.shape not in shapes):
        raise ValueError(f"action has shape {a.shape}; allowed: {allowed}")
    a = a.reshape(n).astype(np.float64)
    if not np.all(np.isfinite(a)):
        raise ValueError(f"action={a.tolist()} is not finite (NaN or inf); allowed: {allowed}")
    return np.clip(a, -1.0, 1.0)


def batch_actions(action, n: int) -> np.ndarray:
    """A batch of ``n`` actions, one per sub-env of a vector env, as a clipped float64 (n,) array.

    Accepted: a real array (or nested list) of n elements, shape (n,) or (n, 1).
    """
    return action_array(action, n, None, f"a finite real int/float array of shape ({n}, 1) or ({n},), clipped to [-1, 1]")
