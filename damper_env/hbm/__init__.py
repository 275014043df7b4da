"""Multi-harmonic balance (HBM) with alternating frequency-time (AFT) contact forces.

An independent steady-state solver of the blade pair with the wedge damper, in the
manner of NLvib (Krack & Gross 2019) and tmdsimpy (Porter & Brake 2024): it shares only
the assembled linear FE matrices with the time integrator (``_adapter.linear_system``)
and never steps the core. See ``solver`` for the equations and ``aft`` for the contact
law.

    >>> from damper_env.hbm import steady_state, frequency_response
    >>> sol = steady_state(23.6, damper_mass=0.2)
    >>> sol.tip_amplitude            # (left, right), m
"""

from .solver import (
    CONTROL_HOLD,
    DEFAULT_HARMONICS,
    DEFAULT_SAMPLES,
    OPEN_SAMPLES,
    PeriodicSolution,
    frequency_response,
    steady_state,
)

__all__ = [
    "CONTROL_HOLD",
    "DEFAULT_HARMONICS",
    "DEFAULT_SAMPLES",
    "OPEN_SAMPLES",
    "PeriodicSolution",
    "frequency_response",
    "steady_state",
]
