"""Multi-harmonic balance (HBM) with alternating frequency-time (AFT) contact forces.

An independent steady-state solver of the blade pair with the wedge damper, in the
manner of NLvib (Krack & Gross 2019) and tmdsimpy (Porter & Brake 2024): numpy and
scipy only; it shares only the assembled linear FE matrices with the time integrator
(``_adapter.linear_system``, the one function that reads ``physics.model.assemble``) and
never steps the core. ``solver`` has the equations, ``aft`` the contact law.

    >>> from damper_env.hbm import steady_state, frequency_response
    >>> sol = steady_state(23.6, damper_mass=0.2)
    >>> sol.tip_amplitude            # (left, right), m: 2.09e-3, 3.57e-3

Choices and their evidence:

* Harmonics H = 7 (``DEFAULT_HARMONICS``), from ``benchmarks/hbm_convergence.py``: the
  larger tip within 0.06 % of H = 41 at the passive peaks of 0.1 / 0.2 / 0.5 kg, off-peak,
  for the tuned synchronous law and with both faces opening; friction energy within 0.3 %
  except under micro-slip (0.2 kg at 25 Hz: -6 % of 13 mJ at H = 7, 0.3 % at H = 9).
* Samples N = 256 per period (``DEFAULT_SAMPLES``): the tip moves by < 0.005 % from 256
  to 4096 at H = 7; 1024 (``OPEN_SAMPLES``) once a face opens, whose normal force then has
  kinks and, through the contact dashpot, jumps.
* The slider of a face that sticks throughout (a one-parameter family of periodic
  solutions, ``aft``): for the passive damper the admissible slider nearest the seated one
  (the env's settled start grows the response from rest at the seat), for a schedule the
  passive orbit's slider if admissible, else the middle of the admissible interval
  (``solver._solve_one``). ``tip_amplitude_range`` gives the spread over the family.
* Continuation: plain, along increasing frequency with a secant predictor; the sign of
  det dR/dX is +1 at every point of every cross-checked sweep, so there is no fold to
  turn (``PeriodicSolution.jacobian_sign``).

Also ``design.passive_sweep`` (``python -m damper_env.hbm --sweep``), ``oracle.
optimal_periodic_schedule`` and ``verify.time_response`` (the time-domain check).
"""

from .design import PASSIVE_MASSES, passive_sweep
from .oracle import ScheduleOptimum, optimal_periodic_schedule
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
    "PASSIVE_MASSES",
    "PeriodicSolution",
    "ScheduleOptimum",
    "frequency_response",
    "optimal_periodic_schedule",
    "passive_sweep",
    "steady_state",
]
