"""Contexts: the operating conditions an episode runs at, drawn at reset (CARL's convention).

A context is a dict of named physical features (``CONTEXT_FEATURES``). The envs take
``contexts=``:

* ``None`` (default): the nominal scenario, every episode (the env as it was before
  contexts, bit for bit; no extra RNG draws);
* ``"envelope"``: the default operating envelope ``ENVELOPE``;
* a dict ``{name: (low, high)}`` drawn at every reset (log-uniform or uniform, per
  feature), or ``{name: value}`` held fixed. A name left out stays at its nominal value.

``reset(options={"context": {name: value}})`` pins values for one episode. The episode's
full context (every name, as floats) is in ``info["context"]``. Draws come from the env's
RNG after the frequency and phase draws, and every ranged name is drawn even when pinned,
so ``reset(seed=s)`` reproduces them and draws the same frequency as the nominal env.

Each feature has physical limits (``ContextFeature.limits``); a value or range outside
them raises ``ValueError`` naming the feature, the value and the allowed range.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from ..physics.params import ScenarioParams, check_real
from ..physics.scenario import max_excitation_amplitude, passive_load

__all__ = ["CONTEXT_NAMES", "CONTEXT_FEATURES", "ENVELOPE", "ContextFeature", "ContextSpec", "make_contexts",
           "nominal_context", "context_limits", "context_scenario", "matrix_scenario", "check_context"]

#: the context features, in the order of ``info["context"]`` and of the observed context
CONTEXT_NAMES = ("excitation_amplitude", "friction_coefficient", "contact_stiffness", "rotor_speed")


@dataclasses.dataclass(frozen=True)
class ContextFeature:
    """One context feature: its unit, how a range is drawn, and why its limits are what they are."""

    name: str
    unit: str
    log: bool  # drawn log-uniform over a range (else uniform)
    reason: str  # of the physical limits


CONTEXT_FEATURES = {
    "excitation_amplitude": ContextFeature(
        "excitation_amplitude", "N/m", True,
        "(0, max_excitation_amplitude]: the env's own bound (static tip deflection L/250, 2.6 kN/m by default)"),
    "friction_coefficient": ContextFeature(
        "friction_coefficient", "-", False,
        "(0, 1]: dry metal contacts at temperature lie within 0.1-0.8 (Sanliturk et al. 2001); above 1 the "
        "Coulomb model of a cleaned, oxidised face means little"),
    "contact_stiffness": ContextFeature(
        "contact_stiffness", "N/m", True,
        "[2.5e7, 4e8]: a quarter to 4 x the nominal 1e8 N/m, the spread of measured line-contact stiffness "
        "(Firrone et al. 2011: 10-40 N/um per mm), the range this project simulates and tests. Sets the "
        "normal and the tangential stiffness of both faces"),
    "rotor_speed": ContextFeature(
        "rotor_speed", "rad/s", False,
        "(0, sqrt(max_load / (m R))]: the damper's centrifugal load m Omega^2 R must stay within the "
        "actuator's range (the observation's load scaling; 544 rad/s for 0.2 kg). It sets the centrifugal "
        "load only: the excitation frequency is drawn on its own, and the blades have no spin stiffening"),
}

#: the default operating envelope (``contexts="envelope"``): excitation x0.25 to x1.67 of the
#: nominal 120 N/m, mu 0.25-0.6, contact stiffness x0.5 to x2. The optimal passive load grows as
#: excitation / mu: at the corner (200 N/m, mu 0.25) twice the nominal optimum's 7.9 kN, two
#: thirds of the actuator's 23.7 kN, which leaves room to modulate.
ENVELOPE = {
    "excitation_amplitude": (30.0, 200.0),
    "friction_coefficient": (0.25, 0.6),
    "contact_stiffness": (0.5e8, 2.0e8),
}
#: contact stiffness limits, N/m (see CONTEXT_FEATURES)
STIFFNESS_LIMITS = (2.5e7, 4.0e8)


def nominal_context(sc: ScenarioParams) -> dict:
    """The scenario's own values of every context feature."""
    d = sc.damper
    if d.normal_stiffness != d.tangential_stiffness:
        stiffness = float("nan")  # not one number; only reported, never simulated from
    else:
        stiffness = float(d.normal_stiffness)
    return {
        "excitation_amplitude": float(sc.excitation.amplitude),
        "friction_coefficient": float(d.friction_coefficient),
        "contact_stiffness": stiffness,
        "rotor_speed": float(sc.excitation.rotor_speed),
    }


def context_limits(sc: ScenarioParams) -> dict:
    """``{name: (low, high, low_open)}``: the physical limits of each feature for scenario ``sc``."""
    omega_max = math.sqrt(sc.actuator.max_load / (sc.damper.mass * sc.damper.radius))
    return {
        "excitation_amplitude": (0.0, max_excitation_amplitude(sc), True),
        "friction_coefficient": (0.0, 1.0, True),
        "contact_stiffness": (STIFFNESS_LIMITS[0], STIFFNESS_LIMITS[1], False),
        "rotor_speed": (0.0, omega_max, True),
    }


def _check_value(name: str, value, limits: dict, where: str) -> float:
    lo, hi, low_open = limits[name]
    try:
        return check_real(f"{where}[{name!r}]", value, lo, hi, low_open=low_open)
    except ValueError as err:
        raise ValueError(f"{err} ({CONTEXT_FEATURES[name].reason})") from None


def _check_names(names, where: str) -> None:
    unknown = [n for n in names if n not in CONTEXT_FEATURES]
    if unknown:
        raise ValueError(f"{where} has unknown context name(s) {unknown}; known: {list(CONTEXT_NAMES)}")


@dataclasses.dataclass(frozen=True)
class ContextSpec:
    """Validated ``contexts``: the nominal context, the fixed values and the drawn ranges."""

    nominal: tuple  # (name, value) for every name, the scenario's own values
    fixed: tuple  # (name, value)
    ranges: tuple  # (name, low, high)
    limits: tuple  # (name, (low, high, low_open)) for every name

    def base(self) -> dict:
        """The context before any draw: nominal values with the fixed ones replaced."""
        ctx = dict(self.nominal)
        ctx.update(dict(self.fixed))
        return ctx

    def draw(self, rng: np.random.Generator, pinned: dict | None = None) -> dict:
        """One episode's full context: every range drawn from ``rng`` (always, so that the
        stream does not depend on ``pinned``), then ``pinned`` values (already checked) set."""
        ctx = self.base()
        for name, lo, hi in self.ranges:
            u = float(rng.random())
            if CONTEXT_FEATURES[name].log:
                ctx[name] = math.exp(math.log(lo) + u * (math.log(hi) - math.log(lo)))
            else:
                ctx[name] = lo + u * (hi - lo)
        ctx.update(pinned or {})
        return ctx

    def check_pinned(self, pinned) -> dict:
        """``reset(options={"context": ...})`` checked: single values within the physical limits."""
        if not isinstance(pinned, dict):
            raise ValueError(f"options['context']={pinned!r} must be a dict {{name: value}}; names: "
                             f"{list(CONTEXT_NAMES)}")
        _check_names(pinned, "options['context']")
        limits = dict(self.limits)
        return {n: _check_value(n, v, limits, "options['context']") for n, v in pinned.items()}

    def scale(self, ctx: dict) -> np.ndarray:
        """The observed context: each feature mapped linearly from its range (drawn, else the
        default envelope's, else nominal -+ 20 %) to [-1, 1]; a value outside maps beyond."""
        out = np.empty(len(CONTEXT_NAMES))
        for j, name in enumerate(CONTEXT_NAMES):
            lo, hi = self.scale_range(name)
            out[j] = (2.0 * ctx[name] - lo - hi) / (hi - lo)
        return out

    def scale_range(self, name: str) -> tuple[float, float]:
        for n, lo, hi in self.ranges:
            if n == name:
                return lo, hi
        if name in ENVELOPE:
            return ENVELOPE[name]
        v = dict(self.nominal)[name]
        return 0.8 * v, 1.2 * v

    def scale_bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """Bounds of ``scale`` over the physical limits (the observation space's)."""
        lim = dict(self.limits)
        low, high = np.empty(len(CONTEXT_NAMES)), np.empty(len(CONTEXT_NAMES))
        for j, name in enumerate(CONTEXT_NAMES):
            lo, hi = self.scale_range(name)
            a, b, _ = lim[name]
            low[j], high[j] = (2.0 * a - lo - hi) / (hi - lo), (2.0 * b - lo - hi) / (hi - lo)
        return low, high


def make_contexts(contexts, sc: ScenarioParams) -> ContextSpec | None:
    """Validate the ``contexts`` argument for scenario ``sc``; None stays None."""
    if contexts is None:
        return None
    if isinstance(contexts, str):
        if contexts != "envelope":
            raise ValueError(f"contexts={contexts!r} must be None, 'envelope' or a dict {{name: (low, high) or value}}")
        contexts = ENVELOPE
    if not isinstance(contexts, dict):
        raise ValueError(f"contexts={contexts!r} must be None, 'envelope' or a dict {{name: (low, high) or value}}, "
                         f"got {type(contexts).__name__}")
    _check_names(contexts, f"contexts={contexts!r}")
    if "contact_stiffness" in contexts and sc.damper.normal_stiffness != sc.damper.tangential_stiffness:
        raise ValueError("contexts['contact_stiffness'] sets both contact stiffnesses; it cannot be combined with "
                         "physics overrides that make them differ")
    limits = context_limits(sc)
    fixed, ranges = [], []
    for name, val in contexts.items():
        if isinstance(val, (tuple, list)):
            if len(val) != 2:
                raise ValueError(f"contexts[{name!r}]={val!r} must be a (low, high) pair or a single number")
            lo = _check_value(name, val[0], limits, "contexts")
            hi = _check_value(name, val[1], limits, "contexts")
            if lo > hi:
                raise ValueError(f"contexts[{name!r}]={val!r}: low {lo!r} > high {hi!r}")
            if lo == hi:
                fixed.append((name, lo))
            else:
                ranges.append((name, lo, hi))
        else:
            fixed.append((name, _check_value(name, val, limits, "contexts")))
    order = {n: i for i, n in enumerate(CONTEXT_NAMES)}
    fixed.sort(key=lambda t: order[t[0]])
    ranges.sort(key=lambda t: order[t[0]])
    return ContextSpec(nominal=tuple(nominal_context(sc).items()), fixed=tuple(fixed), ranges=tuple(ranges),
                       limits=tuple(limits.items()))


def check_context(ctx: dict, sc: ScenarioParams) -> None:
    """Checks of a full context that need the scenario: the passive load stays positive."""
    p = passive_load(context_scenario(sc, ctx))
    if not p > 0.0:
        raise ValueError(f"context rotor_speed={ctx['rotor_speed']!r} rad/s gives a passive radial load {p:.4g} N; "
                         "it must be > 0 (the damper must be pressed against the platforms)")


def context_scenario(sc: ScenarioParams, ctx: dict) -> ScenarioParams:
    """Scenario ``sc`` at context ``ctx`` (every feature set, the amplitude included)."""
    damper = sc.damper
    if not math.isnan(ctx["contact_stiffness"]):
        k = ctx["contact_stiffness"]
        damper = dataclasses.replace(damper, normal_stiffness=k, tangential_stiffness=k)
    damper = dataclasses.replace(damper, friction_coefficient=ctx["friction_coefficient"])
    exc = dataclasses.replace(sc.excitation, amplitude=ctx["excitation_amplitude"], rotor_speed=ctx["rotor_speed"])
    return dataclasses.replace(sc, damper=damper, excitation=exc)


def matrix_scenario(sc: ScenarioParams, ctx: dict) -> ScenarioParams:
    """The scenario the step matrices are built (and cached) for: ``context_scenario`` with
    the nominal amplitude, since the excitation level is an input, not in the matrices."""
    return context_scenario(sc, {**ctx, "excitation_amplitude": sc.excitation.amplitude})
