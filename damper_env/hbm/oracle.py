"""The optimal periodic load schedule at one frequency (an oracle), by HBM, verified in time.

``optimal_periodic_schedule`` minimises the larger blade's tip amplitude over the
schedules P(theta) = P0 + c1 cos theta + s1 sin theta + c2 cos 2 theta + s2 sin 2 theta of
``SemiActiveDamperCycle-v0`` (harmonics=2), in that env's action bounds (P0 in
[0, max_load], each c_k, s_k in [-max_load / 2, max_load / 2], the load clipped to
[0, max_load]), through the env's 1 ms hold and actuator lag. Each objective value is an
HBM steady state, solved as ``steady_state`` solves it, and where a face sticks
throughout, the worst tip amplitude over its admissible sliders (``tip_amplitude_range``):
the env's start transient picks the slider, and an optimiser left with the HBM's choice
seeks schedules where that choice is optimistic (at 25 Hz the verified amplitude was
8 % above the HBM's). A bounded Powell search runs from
several starts (the passive load, the tuned synchronous law, 1x modulations at four
phases about 1.5 passive loads, a 2x one) and the best is then verified by time marching
from the settled start (``verify.time_response``, the per-cycle protocol: 3 s, the last
1 s). It is an oracle: it knows the frequency and the whole periodic regime, which no
causal controller is given.
"""

from __future__ import annotations

import dataclasses
import math
import time

import numpy as np

from ..physics.params import check_real
from .solver import (
    DEFAULT_HARMONICS,
    DEFAULT_SAMPLES,
    _check_schedule,
    _scenario,
    _solve_anchored,
    _solve_one,
    _statics,
)

__all__ = ["ScheduleOptimum", "optimal_periodic_schedule", "default_starts", "schedule_evaluator"]

#: the tuned synchronous law (agents/tuned_laws.json): N0 + A cos(theta + phi)
_TUNED = (15791.367041742977, 7895.683520871488, 0.5235987755982988)


@dataclasses.dataclass(frozen=True)
class ScheduleOptimum:
    """Result of ``optimal_periodic_schedule`` (SI units)."""

    frequency: float
    schedule: dict  # {"mean": P0, "cos": [c1, c2], "sin": [s1, s2]}, N
    hbm_tip_amplitude: np.ndarray  # (2,) m, the HBM's at the optimum
    hbm_objective: float  # m, the larger tip, the worst over a stuck face's admissible sliders
    time_tip_amplitude: np.ndarray | None  # (2,) m, verified by time marching (None if verify=False)
    passive_hbm_tip_amplitude: float  # m, larger blade, the damper on its own load
    actuator_work_per_cycle: float | None  # J, from the time verification
    starts: list  # [(start schedule vector, optimised vector, HBM objective m)]
    evaluations: int
    wall_time_s: float

    @property
    def time_max_tip_amplitude(self) -> float | None:
        return None if self.time_tip_amplitude is None else float(np.max(self.time_tip_amplitude))


def default_starts(fc: float) -> list:
    """The default starts (P0, c1, s1, c2, s2), N, for a damper whose passive load is ``fc``:
    the passive load, the tuned synchronous law, 1x modulations at four phases about 1.5
    passive loads and a 2x one."""
    n0, a, phi = _TUNED
    starts = [[fc, 0, 0, 0, 0], [n0, a * math.cos(phi), -a * math.sin(phi), 0, 0]]
    for ph in (0.0, 0.5 * math.pi, math.pi, 1.5 * math.pi):
        starts.append([1.5 * fc, 0.5 * fc * math.cos(ph), -0.5 * fc * math.sin(ph), 0, 0])
    starts.append([1.5 * fc, 0, 0, 0.5 * fc, 0])
    return starts


def _vector_to_schedule(x):
    return {"mean": float(x[0]), "cos": [float(x[1]), float(x[3])], "sin": [float(x[2]), float(x[4])]}


def schedule_evaluator(frequency, *, damper_mass=0.2, excitation_amplitude=None, physics=None, family=True):
    """A function ``schedule -> PeriodicSolution`` at ``frequency`` Hz, for many schedules at one
    frequency: each is solved as ``steady_state`` solves it (the same member of a stuck
    family, no warm start), with the scenario, the statics and the passive solution (the
    schedules' slider anchor) built once. ``schedule`` as ``steady_state``'s (not None).

    ``family=False`` (a screen: 2-4x faster) solves only the member nearest the passive
    orbit's sliders, without the family's ends: where a face sticks throughout and that
    slider is not admissible, ``steady_state`` would take the middle of the interval instead,
    and ``tip_amplitude_range`` is not filled."""
    sc = _scenario(damper_mass, excitation_amplitude, physics, True)
    f = check_real("frequency", frequency, 0.0, 1e3)
    st = _statics(sc)
    H, N = DEFAULT_HARMONICS, DEFAULT_SAMPLES
    passive = _solve_one(sc, st, f, H, N, False, None)
    P = sc.actuator.max_load

    anchor = passive.contact["slider"][:, 0].copy()

    def solve(schedule):
        sched = _check_schedule(schedule, P, H)
        if not family:
            return _solve_anchored(sc, st, f, H, N, False, sched, None, anchor)
        return _solve_one(sc, st, f, H, N, False, sched, passive=passive)

    solve.passive = passive
    return solve


def optimal_periodic_schedule(frequency, *, damper_mass=0.2, excitation_amplitude=None, physics=None,
                              starts=None, max_evaluations=250, verify=True) -> ScheduleOptimum:
    """The schedule (mean, 1x, 2x) minimising the larger tip amplitude at ``frequency`` Hz.

    Args:
        starts: schedule vectors (P0, c1, s1, c2, s2) in N to start from (default: see
            the module docstring).
        max_evaluations: HBM solves per start (Powell's ``maxfev``).
        verify: also march the optimum in time from the settled start.
    """
    import scipy.optimize

    t0 = time.perf_counter()
    sc = _scenario(damper_mass, excitation_amplitude, physics, True)
    f = check_real("frequency", frequency, 0.0, 1e3)
    n_eval = int(check_real("max_evaluations", max_evaluations, 1, 1e5))
    st = _statics(sc)
    P = sc.actuator.max_load
    fc = st.f_c
    H, N = DEFAULT_HARMONICS, DEFAULT_SAMPLES
    lo = np.array([0.0, -P / 2, -P / 2, -P / 2, -P / 2])
    hi = np.array([P, P / 2, P / 2, P / 2, P / 2])
    if starts is None:
        starts = default_starts(fc)
    starts = [np.asarray(s, float) for s in starts]
    for s in starts:
        if s.shape != (5,):
            raise ValueError(f"starts must be vectors (P0, c1, s1, c2, s2) in N; got one of shape {s.shape}")
    starts = [np.clip(s, lo, hi) for s in starts]
    passive = _solve_one(sc, st, f, H, N, False, None)
    count = 0

    def objective(x):
        # every value solved as steady_state solves it (no warm start), so that the objective
        # is one function of x even where several periodic solutions coexist
        nonlocal count
        count += 1
        sched = _check_schedule(_vector_to_schedule(np.clip(x, lo, hi)), P, H)
        sol = _solve_one(sc, st, f, H, N, False, sched, passive=passive)
        if not sol.converged:
            return 10.0 * passive.max_tip_amplitude
        # the worst over the stuck family: a face's slider is history's (``aft``), and an
        # optimiser would otherwise seek the schedules whose chosen member is optimistic
        return float(sol.tip_amplitude_range[:, 1].max())

    runs = []
    best = (np.inf, None)
    scale = np.maximum(hi - lo, 1.0)
    for s in starts:
        seen = [np.inf, None]  # the best point this run evaluated (Powell may end on a worse one)

        def scaled(u, seen=seen):
            x = lo + np.clip(u, 0.0, 1.0) * scale
            v = objective(x)
            if v < seen[0]:
                seen[0], seen[1] = v, x
            return v

        scipy.optimize.minimize(scaled, (s - lo) / scale, method="Powell", bounds=[(0.0, 1.0)] * 5,
                                options={"maxfev": n_eval, "xtol": 1e-3, "ftol": 1e-4})
        runs.append((s.tolist(), seen[1].tolist(), float(seen[0])))
        if seen[0] < best[0]:
            best = (float(seen[0]), seen[1])
    x = best[1]
    sched = _vector_to_schedule(x)
    sol = _solve_one(sc, st, f, H, N, False, _check_schedule(sched, P, H), passive=passive)
    td_amp = w_act = None
    if verify:
        from .verify import time_response

        td = time_response(f, damper_mass=damper_mass, excitation_amplitude=excitation_amplitude, physics=physics,
                           schedule=sched)
        td_amp, w_act = td["tip_amplitude"], td["actuator_work_per_cycle"]
    return ScheduleOptimum(
        frequency=f, schedule=sched, hbm_tip_amplitude=sol.tip_amplitude, hbm_objective=best[0],
        time_tip_amplitude=td_amp,
        passive_hbm_tip_amplitude=passive.max_tip_amplitude, actuator_work_per_cycle=w_act, starts=runs,
        evaluations=count, wall_time_s=time.perf_counter() - t0,
    )
