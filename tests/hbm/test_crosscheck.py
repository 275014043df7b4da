"""HBM against the env's time integrator (an independent method), both ways, and the stuck
damper against the linear frequency-domain solution.

* Settled start -> HBM: the time integrator run as the envs run it (seated damper, 2 s
  passive warm-up, 3 s, measured over the last 1 s) against ``steady_state``. Acceptance
  of issue 19: 1 % at the passive band peaks of 0.1-0.5 kg, 2 % elsewhere and for load
  schedules (the larger blade's tip amplitude, the evaluation's metric).
* HBM -> time: the time integrator started on the HBM orbit (its state at theta = 0,
  sliders and face statuses included) stays on it: the HBM solution is a periodic orbit of
  the time-domain model, whatever history selected it.
* Stuck damper (the default friction at a sixth of the excitation level, 20 N/m, where
  neither face slips): HBM equals the linear solution (K_s - w^2 M + i w C_s) q = F of the
  assembled matrices, and the time integrator agrees.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from damper_env.hbm import frequency_response, steady_state
from damper_env.hbm.verify import time_response

A, PHI, N0 = 7895.683520871488, 0.5235987755982988, 15791.367041742977  # agents/tuned_laws.json
TUNED = {"mean": N0, "cos": [A * math.cos(PHI)], "sin": [-A * math.sin(PHI)]}


def _rel(a, b):
    return float(np.max(a) / np.max(b) - 1.0)


# band peaks of the passive dampers (agents.evaluation grid; the HBM and the time integrator agree on them)
@pytest.mark.parametrize("mass, f_peak", [(0.1, 23.4), (0.2, 23.6), (0.3, 23.7), (0.5, 23.8)])
def test_passive_peak_within_1_percent(mass, f_peak):
    sol = steady_state(f_peak, damper_mass=mass)
    td = time_response(f_peak, damper_mass=mass)
    assert sol.converged
    assert abs(_rel(sol.tip_amplitude, td["tip_amplitude"])) < 0.01
    assert abs(_rel(sol.root_stress_amplitude, td["root_stress_amplitude"])) < 0.015


@pytest.mark.parametrize("mass, f", [(0.2, 22.4), (0.2, 25.0), (0.2, 27.3), (0.4, 24.6), (0.15, 28.6)])
def test_passive_off_peak_within_2_percent(mass, f):
    sol = steady_state(f, damper_mass=mass)
    td = time_response(f, damper_mass=mass)
    assert abs(_rel(sol.tip_amplitude, td["tip_amplitude"])) < 0.02


def test_passive_band_peak_of_a_response():
    """The band peak over a stretch of the evaluation grid, by continuation, within 1 %."""
    freqs = [23.2, 23.4, 23.5, 23.6, 23.7, 23.8, 24.0]
    sols = frequency_response(freqs, damper_mass=0.2)
    peak_hbm = max(s.max_tip_amplitude for s in sols)
    peak_td = max(time_response(f, damper_mass=0.2)["tip_amplitude"].max() for f in freqs)
    assert abs(peak_hbm / peak_td - 1) < 0.01
    assert all(s.converged for s in sols)
    assert {s.jacobian_sign for s in sols} == {1}  # no fold between the grid points


@pytest.mark.parametrize("f", [22.6, 23.3, 24.4, 27.3])
def test_tuned_schedule_within_2_percent(f):
    sol = steady_state(f, schedule=TUNED)
    td = time_response(f, schedule=TUNED)
    assert abs(_rel(sol.tip_amplitude, td["tip_amplitude"])) < 0.02
    # the actuator's work per cycle (up to +-0.6 J at this schedule): within 8 % or 10 mJ (it
    # moves with the stuck face's slider, which history sets)
    assert sol.actuator_work_per_cycle == pytest.approx(td["actuator_work_per_cycle"], rel=0.08, abs=0.01)


@pytest.mark.parametrize("f, schedule", [(23.0, None), (23.6, None), (23.3, TUNED)])
def test_time_integrator_stays_on_the_hbm_orbit(f, schedule):
    sol = steady_state(f, schedule=schedule, harmonics=15)
    td = time_response(f, schedule=schedule, start=sol, duration=1.5, window=0.5)
    # passive: H truncation only (0.1 %); schedule: also the 1 ms hold's ripple (0.5-0.7 %)
    tol = 0.003 if schedule is None else 0.01
    np.testing.assert_allclose(sol.tip_amplitude, td["tip_amplitude"], rtol=tol)
    np.testing.assert_allclose(sol.friction_energy_per_cycle.sum(), td["friction_energy_per_cycle"].sum(),
                               rtol=0.02 if schedule is None else 0.1)


def test_stuck_face_range_brackets_the_settled_start():
    """Passive 0.2 kg at 23 Hz: the right face sticks throughout; its slider is history's."""
    sol = steady_state(23.0)
    td = time_response(23.0)
    assert sol.contact["stuck_family"][1]
    lo, hi = sol.tip_amplitude_range[1]
    assert lo < hi
    assert lo * 0.999 <= td["tip_amplitude"][1] <= hi * 1.001


def _linear_tips(f, amplitude):
    """Complex tip amplitudes of the stuck linear system, from the assembled matrices."""
    from damper_env.hbm._adapter import scenario_for
    from damper_env.physics.model import assemble

    sc = scenario_for(0.2, amplitude, None)
    M, K, C, G, kc, F, fc, _pd, _ud, vd, tips = assemble(sc)
    cc = 2.0 * sc.damper.contact_damping_ratio * np.sqrt(kc * sc.damper.mass)
    Ks = K + G.T @ (kc[:, None] * G)
    Cs = C + G.T @ (cc[:, None] * G)
    w = 2 * math.pi * f
    ex = sc.excitation
    rhs = ex.amplitude * (F[:, 0] + F[:, 1] * np.exp(-1j * ex.interblade_phase))
    q = np.linalg.solve(Ks - w * w * M + 1j * w * Cs, rhs)
    return q[list(tips)]


@pytest.mark.parametrize("f", [22.5, 23.8, 25.0, 27.3])
def test_stuck_damper_is_the_linear_solution(f):
    sol = steady_state(f, excitation_amplitude=20.0)
    exact = _linear_tips(f, 20.0)
    first = sol.dof_harmonics[list(sol.tip_dofs)]  # (a_1, b_1): x = a_1 cos + b_1 sin
    np.testing.assert_allclose(first[:, 1] - 1j * first[:, 2], exact, rtol=1e-9)
    np.testing.assert_allclose(first[:, 3:], 0.0, atol=1e-12 * np.abs(exact).max())
    exact = np.abs(exact)
    np.testing.assert_allclose(sol.tip_amplitude, exact, rtol=2e-6)  # peak on 2048 points
    assert np.all(sol.contact["status"] == 1)
    np.testing.assert_allclose(sol.friction_energy_per_cycle, 0.0, atol=1e-12)
    td = time_response(f, excitation_amplitude=20.0)
    assert not td["slipped"].any()
    np.testing.assert_allclose(td["tip_amplitude"], exact, rtol=2e-3)


@pytest.mark.parametrize("f", [23.0, 23.5])
def test_opening_faces_orbit(f):
    """A schedule under which both faces open for 7-12 % of the period."""
    sched = {"mean": 4000.0, "cos": [3000.0], "sin": [3000.0]}
    sol = steady_state(f, schedule=sched)
    assert (sol.contact["status"] == 0).any(axis=1).all()
    assert sol.samples >= 1024
    td = time_response(f, schedule=sched, start=sol, duration=1.5, window=0.5)
    assert abs(_rel(sol.tip_amplitude, td["tip_amplitude"])) < 0.02
