"""Root bending stress of the two blades, from each blade's first free node."""

from __future__ import annotations

import math

import numpy as np

from .beam import element_matrices
from .params import ScenarioParams

__all__ = ["STRESS_REF", "root_dofs", "root_stress_coefficients", "root_stress"]

#: reference root bending stress of the per-cycle env's stress term, Pa: about the root stress
#: that goes with a TIP_REF (2 mm) tip amplitude in the first bending pair (the passive
#: optimum's band peak: 3.57 mm and 32.5 MPa, i.e. 18 MPa per 2 mm)
STRESS_REF = 20.0e6


def root_dofs(scenario: ScenarioParams) -> list[int]:
    """State columns of (w1_L, psi1_L, w1_R, psi1_R), the first free node of each blade."""
    ne = scenario.n_elements
    return [0, 1, 2 * ne, 2 * ne + 1]


def root_stress_coefficients(scenario: ScenarioParams) -> np.ndarray:
    """Root bending stress per unit (w1, psi1) of a blade, sigma = M c / I, Pa per (m, rad), (2,).

    (w1, psi1) are the deflection and rotation of the first free node; the reaction moment
    at the clamped node 0 is the first element's stiffness row ``ke[1, 2:4] @ (w1, psi1)``,
    and the outer fibre sits at c = sqrt(12 I / A) / 2 (a rectangular section).
    """
    b = scenario.beam
    ke = element_matrices(b, b.length / scenario.n_elements)[1]
    half_thickness = 0.5 * math.sqrt(12.0 * b.second_moment / b.area)
    return ke[1, 2:4] * half_thickness / b.second_moment


def root_stress(states: np.ndarray, scenario: ScenarioParams, coefficients: np.ndarray | None = None) -> np.ndarray:
    """Root bending stress of the (left, right) blade of each state, Pa, shape (n, 2).

    The left blade's (w1, psi1) are state columns 0-1, the right blade's 2 n_e and 2 n_e + 1
    (``root_dofs``).
    """
    c = root_stress_coefficients(scenario) if coefficients is None else coefficients
    st = np.atleast_2d(states)
    wl, pl, wr, pr = root_dofs(scenario)
    return _stress_pair(st[:, wl], st[:, pl], st[:, wr], st[:, pr], c)


def _stress_pair(w_l, psi_l, w_r, psi_r, c) -> np.ndarray:
    """(left, right) root stress from each blade's first-node (w1, psi1), shape (n, 2)."""
    return np.stack([w_l * c[0] + psi_l * c[1], w_r * c[0] + psi_r * c[1]], axis=-1)
