"""The AFT contact law against closed forms, and its analytic Jacobian against differences.

Oracles:
* a Jenkins element (spring k_t, slip force F = mu N at constant N) driven over a
  relative displacement range 2X dissipates 4 F (X - F / k_t) per cycle (the hysteresis
  loop's area), and sticks throughout below X = F / k_t;
* the periodic play operator against a brute-force march of the same clamp over many
  periods from the anchor;
* the analytic derivatives of the face's nonlinear forces against central differences.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from damper_env.hbm.aft import Basis, FaceLaw, face_forces, play_periodic

LAW = FaceLaw(kn=1e8, kt=1e8, cn=0.0, ct=0.0, mu=0.3)
BASIS = Basis.build(7, 512)
OMEGA = 2 * math.pi * 23.5
N0 = 5000.0  # N


def _coef(mean, a1=0.0, b1=0.0, a3=0.0):
    c = np.zeros(15)
    c[0], c[1], c[2], c[5] = mean, a1, b1, a3
    return c


@pytest.mark.parametrize("x_amp", [2e-5, 5e-5, 1e-4])
def test_jenkins_loop_energy(x_amp):
    P = _coef(N0 / LAW.kn)
    S = _coef(0.0, a1=x_amp)
    r = face_forces(LAW, BASIS, OMEGA, P, S, 0.0)
    F = LAW.mu * N0
    exact = 4 * F * (x_amp - F / LAW.kt)
    assert np.sum(r["T"] * r["dz"]) == pytest.approx(exact, rel=2e-3)
    assert np.abs(r["T"]).max() == pytest.approx(F, rel=1e-12)


def test_jenkins_sticks_below_slip_amplitude():
    P = _coef(N0 / LAW.kn)
    F = LAW.mu * N0
    S = _coef(1e-6, a1=0.9 * F / LAW.kt / 2)  # peak-to-peak below 2 F / k_t
    r = face_forces(LAW, BASIS, OMEGA, P, S, 0.0)
    assert r["stuck_family"]
    assert np.all(r["status"] == 1)
    np.testing.assert_allclose(r["z"], 0.0)  # the anchor is admissible: kept


def test_open_face_carries_no_force():
    P = _coef(-1e-6, a1=3e-6)  # closed only near theta = 0
    S = _coef(0.0, b1=4e-5)
    law = FaceLaw(1e8, 1e8, 4472.0, 4472.0, 0.3)
    r = face_forces(law, BASIS, OMEGA, P, S, 0.0)
    op = r["status"] == 0
    assert op.any() and (~op).any()
    assert np.all(r["N"][op] == 0.0) and np.all(r["T"][op] == 0.0)
    assert np.all(np.abs(r["T"]) <= law.mu * np.maximum(r["N"], 0.0) * (1 + 1e-12) + 1e-9)


def test_play_operator_against_march():
    rng = np.random.default_rng(3)
    th = BASIS.theta
    y = 3e-5 * np.sin(th) + 1e-5 * np.sin(3 * th + 0.4)
    w = 1e-5 * (1.2 + 0.8 * np.cos(th + 1.0)) + 2e-6 * rng.random(th.size)
    for anchor in (-1e-4, 0.0, 2e-5, 1e-4):
        z, *_ = play_periodic(y, w, anchor)
        zm = anchor
        for _ in range(30):  # periods
            out = np.empty_like(y)
            for i in range(y.size):
                zm = min(max(zm, y[i] - w[i]), y[i] + w[i])
                out[i] = zm
        np.testing.assert_allclose(z, out, atol=1e-18)


@pytest.mark.parametrize("case", ["slip", "varying_normal", "stick_family"])
def test_jacobian_against_differences(case):
    law = FaceLaw(1e8, 1e8, 4472.0, 4472.0, 0.3)
    if case == "slip":
        P, S = _coef(5e-5), _coef(1e-6, a1=6e-5, b1=1e-5, a3=4e-6)
    elif case == "varying_normal":
        P, S = _coef(5e-5, a1=2e-5, b1=-1e-5), _coef(0.0, a1=3e-5, a3=-5e-6)
    else:
        P, S = _coef(5e-5, a1=1e-5), _coef(-2e-5, a1=4e-6)
    r = face_forces(law, BASIS, OMEGA, P, S, 0.0)
    h = 1e-11
    for name, jac in (("P", ("dfN_dP", "dfT_dP")), ("S", (None, "dfT_dS"))):
        num_n = np.empty((15, 15))
        num_t = np.empty((15, 15))
        for j in range(15):
            d = np.zeros(15)
            d[j] = h
            args_p = (P + d, S) if name == "P" else (P, S + d)
            args_m = (P - d, S) if name == "P" else (P, S - d)
            rp = face_forces(law, BASIS, OMEGA, *args_p, 0.0, jacobian=False)
            rm = face_forces(law, BASIS, OMEGA, *args_m, 0.0, jacobian=False)
            num_n[:, j] = (rp["fN"] - rm["fN"]) / (2 * h)
            num_t[:, j] = (rp["fT"] - rm["fT"]) / (2 * h)
        scale = max(np.abs(num_t).max(), 1.0)
        if jac[0] is not None:
            np.testing.assert_allclose(r[jac[0]], num_n, atol=1e-4 * scale)
        else:
            np.testing.assert_allclose(num_n, 0.0, atol=1e-4 * scale)
        np.testing.assert_allclose(r[jac[1]], num_t, atol=2e-3 * scale)
