"""Timoshenko beam finite elements for the blades.

The element is the interdependent-interpolation element (IIE) of Friedman & Kosmatka
(1993, Computers & Structures 47, 473-481): cubic transverse displacement and quadratic
cross-section rotation whose coefficients are tied by the homogeneous Timoshenko
equations, so it reproduces static solutions exactly and does not lock. Each node has
the transverse displacement ``w`` (m) and the cross-section rotation ``psi`` (rad).
Mass includes translational and rotary inertia; matrices are integrated by Gauss
quadrature of the shape functions, exact for their polynomial degree.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg

from .params import BeamParams

__all__ = [
    "element_matrices",
    "element_uniform_load",
    "cantilever_matrices",
    "cantilever_frequencies",
]

_GAUSS_X, _GAUSS_W = np.polynomial.legendre.leggauss(6)


def _shape(xi: np.ndarray, le: float, phi: float):
    """IIE shape functions at xi in [0, 1]: (N_w, dN_w/dx, N_psi, dN_psi/dx), each (n, 4)."""
    c = 1.0 / (1.0 + phi)
    x2, x3 = xi**2, xi**3
    nw = c * np.stack(
        [
            2 * x3 - 3 * x2 - phi * xi + 1 + phi,
            le * (x3 - (2 + phi / 2) * x2 + (1 + phi / 2) * xi),
            -(2 * x3 - 3 * x2 - phi * xi),
            le * (x3 - (1 - phi / 2) * x2 - (phi / 2) * xi),
        ],
        axis=-1,
    )
    dnw = (c / le) * np.stack(
        [
            6 * x2 - 6 * xi - phi,
            le * (3 * x2 - (4 + phi) * xi + (1 + phi / 2)),
            -(6 * x2 - 6 * xi - phi),
            le * (3 * x2 - (2 - phi) * xi - phi / 2),
        ],
        axis=-1,
    )
    npsi = c * np.stack(
        [
            (6 / le) * (x2 - xi),
            3 * x2 - (4 + phi) * xi + 1 + phi,
            -(6 / le) * (x2 - xi),
            3 * x2 - (2 - phi) * xi,
        ],
        axis=-1,
    )
    dnpsi = (c / le) * np.stack(
        [
            (6 / le) * (2 * xi - 1),
            6 * xi - (4 + phi),
            -(6 / le) * (2 * xi - 1),
            6 * xi - (2 - phi),
        ],
        axis=-1,
    )
    return nw, dnw, npsi, dnpsi


def element_matrices(beam: BeamParams, le: float):
    """Mass and stiffness of one IIE element of length ``le`` (m): (M, K), each 4x4.

    DOF order (w1, psi1, w2, psi2); units kg, kg m, kg m^2 and N/m, N, N m.
    """
    ei = beam.youngs_modulus * beam.second_moment
    kga = beam.shear_factor * beam.shear_modulus * beam.area
    phi = 12.0 * ei / (kga * le**2)
    xi = 0.5 * (_GAUSS_X + 1.0)
    wq = 0.5 * _GAUSS_W * le
    nw, dnw, npsi, dnpsi = _shape(xi, le, phi)
    rho = beam.density
    m = rho * beam.area * np.einsum("q,qi,qj->ij", wq, nw, nw)
    m += rho * beam.second_moment * np.einsum("q,qi,qj->ij", wq, npsi, npsi)
    gam = dnw - npsi
    k = ei * np.einsum("q,qi,qj->ij", wq, dnpsi, dnpsi)
    k += kga * np.einsum("q,qi,qj->ij", wq, gam, gam)
    return 0.5 * (m + m.T), 0.5 * (k + k.T)


def element_uniform_load(beam: BeamParams, le: float) -> np.ndarray:
    """Consistent nodal loads (N, N m) of a unit uniform transverse load (1 N/m)."""
    ei = beam.youngs_modulus * beam.second_moment
    kga = beam.shear_factor * beam.shear_modulus * beam.area
    phi = 12.0 * ei / (kga * le**2)
    xi = 0.5 * (_GAUSS_X + 1.0)
    nw = _shape(xi, le, phi)[0]
    return (0.5 * _GAUSS_W * le) @ nw


def cantilever_matrices(beam: BeamParams, n_elements: int):
    """Assembled (M, K, f_unit) of a clamped-free blade with the root DOFs removed.

    Returns arrays of size 2*n_elements: DOFs (w_1, psi_1, ..., w_n, psi_n) of nodes
    1..n counted from the root (node 0 is clamped). ``f_unit`` is the consistent load
    vector of a uniform load of 1 N/m.
    """
    if isinstance(n_elements, bool) or not isinstance(n_elements, (int, np.integer)) or n_elements < 1:
        raise ValueError(f"n_elements={n_elements!r} must be an integer >= 1")
    le = beam.length / n_elements
    me, ke = element_matrices(beam, le)
    fe = element_uniform_load(beam, le)
    nd = 2 * (n_elements + 1)
    m = np.zeros((nd, nd))
    k = np.zeros((nd, nd))
    f = np.zeros(nd)
    for e in range(n_elements):
        s = slice(2 * e, 2 * e + 4)
        m[s, s] += me
        k[s, s] += ke
        f[s] += fe
    return m[2:, 2:], k[2:, 2:], f[2:]


def cantilever_frequencies(beam: BeamParams, n_elements: int = 6, n_modes: int = 4) -> np.ndarray:
    """Natural frequencies (Hz) of one clamped-free blade, lowest ``n_modes``."""
    if isinstance(n_modes, bool) or not isinstance(n_modes, (int, np.integer)) or n_modes < 1:
        raise ValueError(f"n_modes={n_modes!r} must be an integer >= 1")
    if n_modes > 2 * n_elements:
        raise ValueError(
            f"n_modes={n_modes!r} exceeds the {2 * n_elements} DOFs of a {n_elements}-element blade"
        )
    m, k, _ = cantilever_matrices(beam, n_elements)
    w2 = scipy.linalg.eigh(k, m, eigvals_only=True, subset_by_index=[0, n_modes - 1])
    return np.sqrt(w2) / (2.0 * np.pi)
