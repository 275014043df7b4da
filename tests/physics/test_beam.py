"""Blade finite elements against independent beam theory.

Oracles (none of them uses the FE code):
* the clamped-free Timoshenko frequency equation (Han, Benaroya & Wei 1999, J. Sound
  Vib. 225, 935-988), evaluated here by a transfer matrix: the Timoshenko ODEs
      kGA (w'' - psi') + rho A omega^2 w = 0
      EI psi'' + kGA (w' - psi) + rho I omega^2 psi = 0
  as Y' = A(omega) Y with Y = (w, w', psi, psi'), Y(L) = expm(A L) Y(0), clamped at 0
  (w = psi = 0) and free at L (shear kGA (w' - psi) = 0, moment EI psi' = 0); the
  natural frequencies are the roots of the 2x2 determinant (bracketing + brentq);
* the Euler-Bernoulli clamped-free roots beta_n L of 1 + cos(bL) cosh(bL) = 0;
* the static tip deflection P L^3 / (3 EI) + P L / (kappa G A) of Timoshenko theory.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.linalg
import scipy.optimize

from damper_env.physics import BeamParams, cantilever_frequencies, cantilever_matrices

E = 2.11e11
NU = 0.3
G_MOD = E / (2 * (1 + NU))
RHO = 7850.0
KAPPA = 5.0 / 6.0
LENGTH = 1.0
WIDTH = 0.05


def rect_beam(slenderness: float) -> BeamParams:
    h = LENGTH / slenderness
    return BeamParams(
        length=LENGTH,
        youngs_modulus=E,
        shear_modulus=G_MOD,
        density=RHO,
        area=WIDTH * h,
        second_moment=WIDTH * h**3 / 12.0,
        shear_factor=KAPPA,
    )


def _free_end_determinant(b: BeamParams, omega: float) -> float:
    ei = b.youngs_modulus * b.second_moment
    kga = b.shear_factor * b.shear_modulus * b.area
    ra = b.density * b.area * omega**2
    ri = b.density * b.second_moment * omega**2
    # Y = (w, w', psi, psi')
    a = np.array(
        [
            [0.0, 1.0, 0.0, 0.0],
            [-ra / kga, 0.0, 0.0, 1.0],  # w'' = psi' - rho A w^2 w / kGA
            [0.0, 0.0, 0.0, 1.0],
            [0.0, -kga / ei, (kga - ri) / ei, 0.0],  # psi'' = -(kGA (w' - psi) + rho I w^2 psi)/EI
        ]
    )
    t = scipy.linalg.expm(a * b.length)
    # clamped root: Y(0) = c1 e_w' + c2 e_psi'
    cols = t[:, [1, 3]]
    shear = cols[1] - cols[2]  # w' - psi
    moment = cols[3]  # psi'
    m = np.vstack([shear, moment])
    # scale so that the sign changes are robust for growing exponentials
    return float(np.linalg.det(m) / (np.abs(m).max() ** 2))


def timoshenko_frequencies(b: BeamParams, n_modes: int) -> np.ndarray:
    """Lowest ``n_modes`` clamped-free Timoshenko frequencies (Hz) by root bracketing."""
    ei = b.youngs_modulus * b.second_moment
    # Euler-Bernoulli estimate of mode n_modes + 1 bounds the scan (Timoshenko is lower)
    bl = (2 * n_modes + 1) * math.pi / 2
    w_max = 1.05 * bl**2 * math.sqrt(ei / (b.density * b.area * b.length**4))
    grid = np.linspace(1e-3 * w_max, w_max, 4000)
    vals = np.array([_free_end_determinant(b, w) for w in grid])
    roots = []
    for i in range(len(grid) - 1):
        if vals[i] == 0.0 or vals[i] * vals[i + 1] < 0.0:
            r = scipy.optimize.brentq(lambda w: _free_end_determinant(b, w), grid[i], grid[i + 1], xtol=1e-12, rtol=1e-14)
            roots.append(r)
        if len(roots) == n_modes:
            break
    assert len(roots) == n_modes, f"found only {len(roots)} roots"
    return np.array(roots) / (2 * math.pi)


EB_BETA_L = np.array([1.8751040687, 4.6940911330, 7.8547574382, 10.9955407349])


def test_oracle_reproduces_euler_bernoulli_roots():
    """Sanity check of the oracle itself: 1 + cos cosh = 0 at the tabulated beta L."""
    x = EB_BETA_L
    assert np.all(np.abs(1 + np.cos(x) * np.cosh(x)) < 1e-6 * np.cosh(x))


@pytest.mark.parametrize("slenderness", [5.0, 10.0, 20.0])
def test_timoshenko_frequencies_match_frequency_equation(slenderness):
    b = rect_beam(slenderness)
    exact = timoshenko_frequencies(b, 4)
    fe = cantilever_frequencies(b, n_elements=40, n_modes=4)
    err = np.abs(fe / exact - 1.0)
    assert err.max() < 2e-3, f"L/h={slenderness}: rel. errors {err}"
    # the slender beams must also differ from Euler-Bernoulli by the shear/rotary effect
    ei = b.youngs_modulus * b.second_moment
    eb = EB_BETA_L**2 * math.sqrt(ei / (b.density * b.area * b.length**4)) / (2 * math.pi)
    assert np.all(exact < eb)


def test_euler_bernoulli_limit():
    b = rect_beam(1000.0)
    ei = b.youngs_modulus * b.second_moment
    eb = EB_BETA_L**2 * math.sqrt(ei / (b.density * b.area * b.length**4)) / (2 * math.pi)
    fe = cantilever_frequencies(b, n_elements=40, n_modes=4)
    np.testing.assert_allclose(fe, eb, rtol=1e-3)


def test_convergence_rate_with_element_count_thick():
    """Thick beam (L/h = 10): the IIE element has a constant shear strain per element,
    so where shear energy matters the frequency error falls as h^2 (measured 2.08 for
    mode 3 over 4-16 elements); consistent mass gives upper bounds."""
    b = rect_beam(10.0)
    exact = timoshenko_frequencies(b, 3)[2]
    ns = np.array([4, 6, 8, 12, 16])
    err = np.array([cantilever_frequencies(b, int(n), 3)[2] / exact - 1.0 for n in ns])
    assert np.all(err > 0)
    slope = -np.polyfit(np.log(ns), np.log(err), 1)[0]
    assert slope >= 1.8, f"observed convergence order {slope:.2f}, errors {err}"


def test_convergence_rate_with_element_count_slender():
    """Euler-Bernoulli limit (L/h = 1e4): cubic Hermite behaviour, error ~ h^4."""
    b = rect_beam(1.0e4)
    ei = b.youngs_modulus * b.second_moment
    exact = EB_BETA_L[2] ** 2 * math.sqrt(ei / (b.density * b.area * b.length**4)) / (2 * math.pi)
    ns = np.array([4, 6, 8, 12, 16])
    err = np.array([cantilever_frequencies(b, int(n), 3)[2] / exact - 1.0 for n in ns])
    assert np.all(err > 0)
    slope = -np.polyfit(np.log(ns), np.log(err), 1)[0]
    assert slope >= 3.5, f"observed convergence order {slope:.2f}, errors {err}"


@pytest.mark.parametrize("n_elements", [1, 3, 6])
@pytest.mark.parametrize("slenderness", [5.0, 20.0])
def test_static_tip_deflection_exact(n_elements, slenderness):
    b = rect_beam(slenderness)
    _, k, _ = cantilever_matrices(b, n_elements)
    p = 1234.5
    f = np.zeros(k.shape[0])
    f[-2] = p  # transverse force at the tip node
    u = np.linalg.solve(k, f)
    exact = p * b.length**3 / (3 * b.youngs_modulus * b.second_moment) + p * b.length / (
        b.shear_factor * b.shear_modulus * b.area
    )
    assert u[-2] == pytest.approx(exact, rel=1e-10)


@pytest.mark.parametrize("field", ["length", "youngs_modulus", "shear_modulus", "density", "area", "second_moment", "shear_factor"])
@pytest.mark.parametrize("value", [-1.0, 0.0, float("nan"), float("inf")])
def test_bad_beam_params(field, value):
    with pytest.raises(ValueError, match=f"BeamParams.{field}"):
        BeamParams(**{field: value})


def test_bad_shear_factor_too_large():
    with pytest.raises(ValueError, match="shear_factor"):
        BeamParams(shear_factor=2.0)


def test_bad_element_count():
    with pytest.raises(ValueError, match="n_elements"):
        cantilever_matrices(BeamParams(), 0)
    with pytest.raises(ValueError, match="n_modes"):
        cantilever_frequencies(BeamParams(), 2, 5)
