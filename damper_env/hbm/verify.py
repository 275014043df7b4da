"""Time-domain checks of HBM solutions with the env's integrator (``damper_env.physics.core``).

The solver never imports this module; it is the independent method the HBM is checked
against (tests, benchmarks) and that verifies the schedules the HBM proposes.

``time_response`` marches the exact piecewise-linear integrator of the envs with the
per-cycle env's inner loop: the schedule P(theta) sampled at the start of every 1 ms
period, clipped to [0, max_load] and held (zero-order hold) through the actuator lag. It
starts either as the envs do (``start="settled"``: the seated damper, a 2 s passive
warm-up, then the schedule with theta = 0) or on an HBM orbit (``start=solution``: the
state of the periodic solution at theta = 0, sliders and face statuses included), and
measures over the last ``window`` s: half the peak-to-peak of each absolute tip (every
substep) and root stress (every 1 ms, as the evaluation), and the friction energy and
actuator work per cycle over the whole number of cycles that ends the window (the ledger
interpolated linearly between 1 ms samples at its start).
"""

from __future__ import annotations

import math

import numpy as np

from .solver import PeriodicSolution, _check_schedule, _scenario

__all__ = ["time_response", "orbit_state"]

CONTROL_PERIOD = 1.0e-3


def orbit_state(model, sol: PeriodicSolution) -> np.ndarray:
    """The env state (1, layout.size) of the HBM orbit ``sol`` at theta = 0."""
    from ..physics import core

    st = core.initial_state(model, 0.0, 1)
    lay = model.layout
    n = model.n_dof
    st[0, :n] = sol.displacements(0.0)[:, 0]
    st[0, n : 2 * n] = sol.velocities(0.0)[:, 0]
    st[0, 2 * n] = sol.actuator_harmonics[0] + sol.actuator_harmonics[1::2].sum()
    c = sol.contact
    kt = model.contact_stiffness[1::2]
    status = c["status"][:, 0]
    # the env's slider: s - (T - c_t sdot) / k_t while stuck (ours), s - T / k_t while slipping
    z = c["slider"][:, 0].copy()
    slip = (status == 2) | (status == 3)
    z[slip] = c["tangential_gap"][slip, 0] - c["friction"][slip, 0] / kt[slip]
    st[0, lay.z : lay.z + 2] = z
    st[0, lay.status : lay.status + 2] = status
    st[0, lay.stored_ref] = core._stored_energy(model, st)[0]
    return st


def time_response(frequency: float, *, damper_mass=0.2, excitation_amplitude=None, physics=None, schedule=None,
                  start="settled", duration=3.0, window=1.0, warmup=2.0, substep=5.0e-4,
                  control_period=CONTROL_PERIOD) -> dict:
    """Steady response by time marching (see the module docstring); SI units.

    ``duration`` and ``window`` are counted from the end of the warm-up (settled start) or
    from the orbit's theta = 0. ``control_period`` (s, a multiple of ``substep``) is the
    period of the schedule's zero-order hold (the per-cycle env's 1 ms). Returns ``tip_amplitude`` (2,), ``root_stress_amplitude``
    (2,), ``friction_energy_per_cycle`` (2,), ``actuator_work_per_cycle``, ``tips`` (n, 2)
    over the window at every substep, ``slipped`` (2,): a face was slipping at some 1 ms
    sample of the window, and ``slider`` (2,) the sliders at the end.
    """
    from ..physics import core
    from ..physics.model import build_model
    from ._adapter import linear_system

    sc = _scenario(damper_mass, excitation_amplitude, physics, schedule is not None)
    model = build_model(sc, substep)
    lay = model.layout
    f_c = float(model.const_force[model.radial_dof])
    sched = None if schedule is None else _check_schedule(schedule, sc.actuator.max_load, 64)
    omega = 2.0 * math.pi * frequency
    ex = sc.excitation
    if isinstance(start, PeriodicSolution):
        st = orbit_state(model, start)
        phase0 = 0.0
    elif start == "settled":
        st = core.initial_state(model, 0.0, 1)
        n_warm = int(round(warmup / substep))
        t_warm = n_warm * substep
        exc = core.excitation_array(frequency, ex.amplitude, -omega * t_warm, ex.interblade_phase, 1)
        core.advance(model, st, 0.0, exc, n_warm)
        st[0, lay.time] = 0.0
        phase0 = 0.0
    else:
        raise ValueError(f"start={start!r} must be 'settled' or a PeriodicSolution")
    exc = core.excitation_array(frequency, ex.amplitude, phase0, ex.interblade_phase, 1)
    n_sub = max(1, int(round(control_period / substep)))
    n_steps = int(round(duration / control_period))
    n_win = int(round(window / control_period))
    ls = linear_system(sc)
    coef = ls.root_stress_coefficients
    rd = list(ls.root_dofs)
    tips, stress, ledger = [], [], []
    slipped = np.zeros(2, bool)
    for k in range(n_steps):
        if k == n_steps - n_win:
            ledger.append([st[0, lay.time], *st[0, lay.d_fric : lay.d_fric + 2], st[0, lay.w_act]])
        if sched is None:
            cmd = 0.0
        else:
            th = omega * st[0, lay.time]
            mean, c, s, _hold = sched
            load = mean + sum(c[j] * math.cos((j + 1) * th) + s[j] * math.sin((j + 1) * th) for j in range(c.size))
            cmd = min(max(load, 0.0), sc.actuator.max_load) - f_c
        rec = k >= n_steps - n_win
        _, h = core.advance(model, st, cmd, exc, n_sub, history=rec)
        if rec:
            tips.append(h[0, :, 0:2])
            slipped |= st[0, lay.status : lay.status + 2] >= 2
            ledger.append([st[0, lay.time], *st[0, lay.d_fric : lay.d_fric + 2], st[0, lay.w_act]])
            q = st[0, rd]
            stress.append([coef[0] * q[0] + coef[1] * q[1], coef[0] * q[2] + coef[1] * q[3]])
    tips = np.concatenate(tips)
    stress = np.array(stress)
    ledger = np.array(ledger)
    t_end = ledger[-1, 0]
    cycles = math.floor((t_end - ledger[0, 0]) * frequency + 1e-9)
    t_a = t_end - cycles / frequency
    start_vals = [np.interp(t_a, ledger[:, 0], ledger[:, j]) for j in (1, 2, 3)]
    per = (ledger[-1, 1:] - np.array(start_vals)) / cycles
    return {
        "tip_amplitude": 0.5 * (tips.max(0) - tips.min(0)),
        "root_stress_amplitude": 0.5 * (stress.max(0) - stress.min(0)),
        "friction_energy_per_cycle": per[:2],
        "actuator_work_per_cycle": float(per[2]),
        "tips": tips,
        "slipped": slipped,
        "slider": st[0, lay.z : lay.z + 2].copy(),
    }
