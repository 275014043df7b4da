"""Baseline controllers of the damper's radial load, batched over envs.

A controller maps the batch of observations (n, 8) of ``SemiActiveDamperEnv`` to
actions (n,) in [-1, 1]. Observation columns: 0 platform relative displacement
(/1e-4 m), 1 its velocity, 2-3 tip displacements (/2 mm), 4 achieved load
(2 P / P_max - 1), 5-6 sin/cos of the excitation phase, 7 excitation frequency (band
mapped to [-1, 1]).

Passive designs are not controllers: they are the env with ``actuation="passive"`` and
``damper_mass=m`` (see ``agents.evaluation``). A trained SB3 model is ``PolicyController``
(``agents.policies.sb3_policy`` as a controller).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from damper_env.physics.params import ScenarioParams

from .policies import sb3_policy

__all__ = [
    "Controller",
    "ConstantLoad",
    "LyapunovSwitching",
    "HomogeneousFriction",
    "SynchronousModulation",
    "TwicePerCycleModulation",
    "StickRelease",
    "ClippedOptimalBrake",
    "PolicyController",
    "load_to_action",
    "CLASSICAL_LAWS",
]

#: actuator load range of the default scenario, N (``ActuatorParams.max_load``); a
#: controller run in an env uses that env's own value (``Controller.bind``)
P_MAX = ScenarioParams().actuator.max_load


def load_to_action(load_n, p_max: float = P_MAX):
    """The action that commands a total radial load of ``load_n`` N (actuator range ``p_max`` N)."""
    return 2.0 * load_n / p_max - 1.0


class Controller:
    """Base class: ``reset(n)`` before an evaluation, then ``__call__(obs) -> actions``."""

    name = "controller"
    #: actuator load range, N; ``bind`` sets it from the env the controller runs in
    max_load: float = P_MAX

    def bind(self, sim) -> None:
        """Take the actuator's load range from the env's simulation (``DamperSim``)."""
        self.max_load = float(sim.max_load)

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
        return np.full(obs.shape[0], load_to_action(self.load, self.max_load))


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
        return np.where(grow, load_to_action(self.high, self.max_load), load_to_action(self.low, self.max_load))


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
        return np.clip(load_to_action(load, self.max_load), -1.0, 1.0)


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
        cos_k, sin_k = self._harmonic(obs)
        ph = self.phase  # a number, or one per env (the per-frequency oracles' verification)
        c, s = (math.cos(ph), math.sin(ph)) if np.ndim(ph) == 0 else (np.cos(ph), np.sin(ph))
        load = self.mean + self.amplitude * (cos_k * c - sin_k * s)
        return np.clip(load_to_action(load, self.max_load), -1.0, 1.0)

    @staticmethod
    def _harmonic(obs):
        """(cos theta, sin theta) of the engine-order phase, from obs 6 and 5."""
        return obs[:, 6], obs[:, 5]


@dataclasses.dataclass
class TwicePerCycleModulation(SynchronousModulation):
    """Normal load modulated at twice the excitation frequency, locked to the engine-order phase.

    N(t) = N0 + A cos(2 theta(t) + phi): two load peaks per cycle, the smooth counterpart of
    a switching law's two switches per cycle (high while the damper slips, low near the
    reversals). Varying the normal load of a friction damper within the cycle is the
    semi-active friction damping of Lane, Ferri & Heck (1992, "Vibration control using
    semi-active friction damping", ASME DE-Vol. 49); this harmonic, phase-locked form is
    ours. Unlike the once-per-cycle law its load has no component at the excitation
    frequency, so it pumps less energy into the blades through the wedge.
    Parameters: mean ``mean`` N0 (N), amplitude ``amplitude`` A (N), phase ``phase`` (rad).
    """

    name: str = "twice_per_cycle"

    @staticmethod
    def _harmonic(obs):
        """(cos 2 theta, sin 2 theta) from the phase's sin/cos (obs 5, 6)."""
        s1, c1 = obs[:, 5], obs[:, 6]
        return c1 * c1 - s1 * s1, 2.0 * s1 * c1


@dataclasses.dataclass
class StickRelease(Controller):
    """Stick-release switching: high load while the platforms' relative velocity is small,
    low load otherwise.

    Near a reversal of the platforms' relative motion (|xdot_rel| below ``threshold``) the
    faces are about to stick or are stuck; the high load clamps them, so the blades load
    the contact springs, and the low load afterwards releases the stored strain energy into
    slip, where friction dissipates it. A switched normal load of this kind is the
    piezoelectric friction damper of Unsal, Niezrecki & Crane (2004, "Two semi-active
    approaches for vibration isolation: piezoelectric friction damper and magnetorheological
    damper", IEEE Int. Conf. Mechatronics); the velocity-threshold form is ours.
    Parameters: ``high`` and ``low`` loads (N), ``threshold`` on |obs[1]| (the relative
    velocity in units of 1e-4 m x 2 pi 25 Hz, i.e. 15.7 mm/s).
    """

    high: float
    low: float
    threshold: float
    name: str = "stick_release"

    def __call__(self, obs):
        stick = np.abs(obs[:, 1]) < self.threshold
        return np.where(stick, load_to_action(self.high, self.max_load), load_to_action(self.low, self.max_load))


@dataclasses.dataclass
class ClippedOptimalBrake(Controller):
    """On-off clamp of the brake (``actuation="brake"``) after Karnopp's clipped-optimal idea.

    A semi-active device can apply a desired force only while that force opposes the motion
    it acts on (Karnopp, Crosby & Harwood 1974, skyhook; clipped optimal: Dyke, Spencer,
    Sain & Carlson 1996, Smart Mater. Struct. 5, 565-575). Here the desired radial force on
    the wedge is synchronous, of the sign of cos(theta + phase) (the force actuator's best
    law is a synchronous load), and the brake can apply it while it opposes the wedge's
    radial velocity v_r: the clamp is ``on`` (N) then and ``off`` else. It measures v_r (a
    velocity sensor on the damper, which the observation and so the agents do not have),
    read from the env it is bound to. Parameters: ``on``, ``off`` (N), ``phase`` (rad).
    """

    on: float
    off: float
    phase: float
    name: str = "clipped_optimal_brake"

    def bind(self, sim) -> None:
        super().bind(sim)
        self._sim = sim
        self._iv = sim.model.n_dof + sim.model.radial_dof

    def __call__(self, obs):
        vr = self._sim.states[:, self._iv]
        desired = obs[:, 6] * math.cos(self.phase) - obs[:, 5] * math.sin(self.phase)  # cos(theta + phase)
        clamp = desired * vr < 0.0
        return np.where(clamp, load_to_action(self.on, self.max_load), load_to_action(self.off, self.max_load))

    def params(self) -> dict:
        return {"on": self.on, "off": self.off, "phase": self.phase}


class PolicyController(Controller):
    """A trained SB3 policy, deterministic.

    ``obs_normalizer``: the training run's ``VecNormalize`` (loaded from its
    ``vecnormalize.pkl``), whose frozen statistics normalise the observations as in
    training; None for a run trained on raw observations.
    """

    def __init__(self, model, name: str, obs_normalizer=None):
        self.model = model
        self.name = name
        self.obs_normalizer = obs_normalizer

    def __call__(self, obs):
        act = sb3_policy(self.model, self.obs_normalizer)(obs)
        return np.asarray(act, dtype=np.float64).reshape(-1)

    def params(self) -> dict:
        return {}


CLASSICAL_LAWS = {
    "constant_load": ConstantLoad,  # tuned as a law with the brake only (a constant clamp)
    "lyapunov_switching": LyapunovSwitching,
    "homogeneous_friction": HomogeneousFriction,
    "synchronous_modulation": SynchronousModulation,
    "twice_per_cycle": TwicePerCycleModulation,
    "stick_release": StickRelease,
    "clipped_optimal_brake": ClippedOptimalBrake,  # tuned with the brake only
}
