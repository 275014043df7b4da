"""Baseline controllers of the damper's radial load, batched over envs.

A controller maps the batch of observations (n, 8) of ``SemiActiveDamperEnv`` to
actions (n,) in [-1, 1]. Observation columns: 0 platform relative displacement
(/1e-4 m), 1 its velocity, 2-3 tip displacements (/2 mm), 4 achieved load
(2 P / P_max - 1), 5-6 sin/cos of the excitation phase, 7 excitation frequency (band
mapped to [-1, 1]).

Passive designs are not controllers: they are the env with ``actuation="passive"`` and
``damper_mass=m`` (see ``agents.evaluation``).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

__all__ = [
    "Controller",
    "ConstantLoad",
    "LyapunovSwitching",
    "HomogeneousFriction",
    "SynchronousModulation",
    "PolicyController",
    "load_to_action",
    "CLASSICAL_LAWS",
]

#: default actuator load range, N (ActuatorParams.max_load)
P_MAX = 1.2 * 0.5 * (2 * math.pi * 50.0) ** 2 * 0.4


def load_to_action(load_n: float, p_max: float = P_MAX) -> float:
    """The action that commands a total radial load of ``load_n`` N."""
    return 2.0 * load_n / p_max - 1.0


class Controller:
    """Base class: ``reset(n)`` before an evaluation, then ``__call__(obs) -> actions``."""

    name = "controller"

    def reset(self, n_env: int) -> None:
        pass

    def __call__(self, obs: np.ndarray) -> np.ndarray:  # pragma: no cover - abstract
        raise NotImplementedError

    def params(self) -> dict:
        return dataclasses.asdict(self) if dataclasses.is_dataclass(self) else {}


@dataclasses.dataclass
class ConstantLoad(Controller):
    """A constant commanded radial load ``load`` (N): the scheduled-oracle building block."""

    load: float
    name: str = "constant_load"

    def __call__(self, obs):
        return np.full(obs.shape[0], load_to_action(self.load))


@dataclasses.dataclass
class LyapunovSwitching(Controller):
    """Bang-bang switching law that maximises the instantaneous dissipation.

    After Dupont, Kasturi & Stokes (1997, J. Sound Vib. 202, 203-218), "Semi-active control
    of friction dampers": the normal load is switched high while the platforms' relative
    displacement grows in magnitude (x * xdot > 0, the contact spring is being loaded and
    the friction force opposes the structure's motion) and low while it returns.
    Parameters: ``high`` and ``low`` loads, N.
    """

    high: float
    low: float
    name: str = "lyapunov_switching"

    def __call__(self, obs):
        grow = obs[:, 0] * obs[:, 1] > 0.0
        return np.where(grow, load_to_action(self.high), load_to_action(self.low))


@dataclasses.dataclass
class HomogeneousFriction(Controller):
    """Modulated homogeneous friction (Inaudi 1997, Earthquake Eng. Struct. Dyn. 26, 361-376).

    The normal load is proportional to the magnitude of the damper's relative displacement,
    N = N0 + g |x_rel|, which makes the friction force a homogeneous function of the
    motion and the loop a parallelogram whose area grows with amplitude squared, like a
    linear damper. Parameters: ``offset`` N0 (N) and ``gain`` g (N per 1e-4 m).
    """

    offset: float
    gain: float
    name: str = "homogeneous_friction"

    def __call__(self, obs):
        load = self.offset + self.gain * np.abs(obs[:, 0])
        return np.clip(load_to_action(load), -1.0, 1.0)


@dataclasses.dataclass
class SynchronousModulation(Controller):
    """Normal load modulated at the excitation frequency, locked to the engine-order phase.

    N(t) = N0 + A cos(theta(t) + phi), with theta the excitation phase from the
    once-per-revolution signal: the harmonic normal-load control studied for friction
    interfaces by Gaul & Nitsche (2000, "Friction control for vibration suppression",
    Mech. Syst. Signal Process. 14, 139-150). On the wedge it also acts as a harmonic force
    on the platforms (the load's tangential components), so it is partly active.
    Parameters: mean ``mean`` N0 (N), amplitude ``amplitude`` A (N), phase ``phase`` (rad).
    """

    mean: float
    amplitude: float
    phase: float
    name: str = "synchronous_modulation"

    def __call__(self, obs):
        c, s = math.cos(self.phase), math.sin(self.phase)
        load = self.mean + self.amplitude * (obs[:, 6] * c - obs[:, 5] * s)
        return np.clip(load_to_action(load), -1.0, 1.0)


class PolicyController(Controller):
    """A trained SB3 policy, deterministic."""

    def __init__(self, model, name: str):
        self.model = model
        self.name = name

    def __call__(self, obs):
        act, _ = self.model.predict(obs, deterministic=True)
        return np.asarray(act, dtype=np.float64).reshape(-1)

    def params(self) -> dict:
        return {}


CLASSICAL_LAWS = {
    "lyapunov_switching": LyapunovSwitching,
    "homogeneous_friction": HomogeneousFriction,
    "synchronous_modulation": SynchronousModulation,
}
