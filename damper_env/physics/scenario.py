"""A scenario from user arguments: the ``physics`` override dict and the accepted ranges.

Shared by the envs (``damper_env.envs.config.make_config``) and the harmonic-balance solver
(``damper_env.hbm``), which must not import the envs (their package pulls in SB3 and torch).
"""

from __future__ import annotations

import dataclasses
import math

from .params import GRAVITY, ScenarioParams

__all__ = ["PHYSICS_GROUPS", "OVERRIDE_KEYS", "MAX_STATIC_DEFLECTION", "FREQ_BOUND", "apply_overrides",
           "max_excitation_amplitude", "frequency_range", "passive_load", "replace_group"]

#: parameter groups of ``ScenarioParams`` that ``physics={group: {name: value}}`` overrides
PHYSICS_GROUPS = ("beam", "damper", "excitation", "actuator")
#: top-level scalars ``physics`` may set directly
OVERRIDE_KEYS = ("material_loss", "band")
#: static tip deflection, as a fraction of the blade length, of the largest accepted
#: excitation (see ``max_excitation_amplitude``)
MAX_STATIC_DEFLECTION = 1.0 / 250.0
#: bound of the scaled excitation frequency (band mapped to [-1, 1]); accepted frequencies
#: lie within the band's centre +- FREQ_BOUND half-widths
FREQ_BOUND = 50.0


def replace_group(key: str, group, val, error: type[Exception] = TypeError):
    """``group`` (a parameter dataclass) with the overrides ``val`` (``physics[key]``, a dict
    of its field names); a malformed one raises ``error`` naming it."""
    if not isinstance(val, dict):
        raise error(f"physics[{key!r}]={val!r} must be a dict, got {type(val).__name__}")
    names = {f.name for f in dataclasses.fields(group)}
    for k in val:
        if k not in names:
            raise error(f"unknown physics parameter {key}.{k}; known: {sorted(names)}")
    return dataclasses.replace(group, **val)


def apply_overrides(sc: ScenarioParams, physics: dict | None, error: type[Exception] = TypeError) -> ScenarioParams:
    """Apply ``{"damper": {"friction_coefficient": 0.5}, "material_loss": 1e-4, ...}``.

    A malformed override raises ``error`` (the envs raise ``TypeError``) naming it.
    """
    if physics is None:
        return sc
    if not isinstance(physics, dict):
        raise error(f"physics={physics!r} must be a dict of overrides, got {type(physics).__name__}; e.g. "
                    "{'damper': {'friction_coefficient': 0.5}, 'material_loss': 1e-4}")
    top = {}
    for key, val in physics.items():
        if key in PHYSICS_GROUPS:
            if key == "damper" and isinstance(val, dict) and "mass" in val:
                raise error(
                    f"physics['damper']['mass']={val['mass']!r} is not an override: set the mass with damper_mass"
                )
            top[key] = replace_group(key, getattr(sc, key), val, error)
        elif key in OVERRIDE_KEYS:
            top[key] = val
        else:
            raise error(f"unknown physics override {key!r}; known: {list(PHYSICS_GROUPS) + list(OVERRIDE_KEYS)}")
    return dataclasses.replace(sc, **top)


def max_excitation_amplitude(sc: ScenarioParams) -> float:
    """Largest accepted ``excitation_amplitude`` (N/m) for the scenario's blade.

    The uniform load q whose static tip deflection q L^4 / (8 E I) is ``MAX_STATIC_DEFLECTION``
    (L / 250) of the blade length: 2.6 kN/m by default, 22 x the default 120 N/m. At
    resonance with the damper released the tip amplitude is about 28 x the static deflection
    (material damping 1.8 %), i.e. 11 % of the blade length at this load. Beyond that the
    linear (small-deflection) beam model means nothing, and around 3e4 N/m the computed tip
    moves more than the blade length (a ``DivergenceError``).
    """
    b = sc.beam
    return MAX_STATIC_DEFLECTION * b.length * 8.0 * b.youngs_modulus * b.second_moment / b.length**4


def frequency_range(band: tuple[float, float]) -> tuple[float, float]:
    """(low, high) of the accepted excitation frequencies, Hz, as ``check_real`` bounds (low open).

    The scaled frequency obs[7] = (2 f - lo - hi) / (hi - lo) must stay within +-``FREQ_BOUND``:
    f within the band's centre +- FREQ_BOUND half-widths, and above 0 (for the default
    22-29 Hz band: (0, 200.5] Hz).
    """
    lo, hi = band
    c, w = 0.5 * (lo + hi), 0.5 * (hi - lo)
    return max(0.0, c - FREQ_BOUND * w), c + FREQ_BOUND * w


def passive_load(sc: ScenarioParams) -> float:
    """The damper's own radial load at rest, m Omega^2 R - m g cos(gravity_angle), N."""
    return sc.centrifugal_load - sc.damper.mass * GRAVITY * math.cos(sc.excitation.gravity_angle)
