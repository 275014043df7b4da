"""The one place where the harmonic-balance solver reads the physics model.

``linear_system`` reads the assembled linear FE matrices of the coupled system
(``damper_env.physics.model.assemble``) and nothing else of the time integrator: no step
matrix, no core function. Every other module of ``damper_env.hbm`` works on the
``LinearSystem`` record it returns. ``assemble`` is being turned from an 11-item tuple into
a named record (issue 17); both are read here, by name when the record has names.

What is read, all SI:

* ``mass``, ``stiffness`` (blades only), ``damping`` (Kelvin-Voigt, eta K): (n, n);
* ``gap_matrix`` G (4, n): the gaps (p_L, s_L, p_R, s_R) = G q;
* ``contact_stiffness`` (k_n, k_t, k_n, k_t);
* ``load_vectors`` (n, 2): consistent loads of 1 N/m on the left / right blade;
* ``const_force`` (n,): centrifugal + gravity on the wedge;
* ``tangential_dof``, ``radial_dof`` (the wedge's u_d, v_d) and ``tip_dofs``.

Two quantities the assembly does not carry are rebuilt here from the parameters, with the
formulas of the physics model: the contact dashpots c = 2 zeta_c sqrt(k m_d) of each
spring (``model._build_matrices``), and the root-stress coefficients sigma = M c / I of
the first element's clamped-end moment (``envs.per_cycle.root_stress_coefficients``).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from ..physics import element_matrices
from ..physics import model as _model
from ..physics.params import GRAVITY, ScenarioParams, check_real
from ..physics.scenario import apply_overrides, max_excitation_amplitude
from ..physics.scenario import frequency_range as _frequency_range

__all__ = ["LinearSystem", "linear_system", "scenario_for", "frequency_range", "PhysicsOverrideError"]


class PhysicsOverrideError(ValueError, TypeError):
    """A bad ``physics`` override: a ValueError, and a TypeError as the envs raise."""


def scenario_for(damper_mass=0.2, excitation_amplitude=None, physics=None) -> ScenarioParams:
    """The scenario the envs build from these arguments (``envs.semi_active.make_config``).

    The overrides and ranges are the envs' own (``damper_env.physics.scenario``), so the
    solver need not import the envs (whose package pulls in stable-baselines3 and torch);
    ``tests/hbm`` checks that both give the same scenario. Bad values raise ``ValueError``
    naming the argument, the value and what is allowed.
    """
    sc = apply_overrides(ScenarioParams(), physics, error=PhysicsOverrideError)
    mass = check_real("damper_mass", damper_mass, 0.0, 10.0)
    exc = sc.excitation
    a_max = max_excitation_amplitude(sc)
    if excitation_amplitude is not None:
        if "amplitude" in ((physics or {}).get("excitation") or {}):
            raise ValueError(f"excitation_amplitude={excitation_amplitude!r} and physics['excitation']"
                             "['amplitude'] are both given; give one")
        exc = dataclasses.replace(exc, amplitude=check_real("excitation_amplitude", excitation_amplitude, 0.0,
                                                            a_max, low_open=False))
    sc = dataclasses.replace(sc, damper=dataclasses.replace(sc.damper, mass=mass), excitation=exc)
    check_real("excitation_amplitude", sc.excitation.amplitude, 0.0, a_max, low_open=False)
    p_rest = sc.centrifugal_load - mass * GRAVITY * math.cos(sc.excitation.gravity_angle)
    if not p_rest > 0.0:
        raise ValueError(f"the passive radial load m Omega^2 R - m g cos(gravity_angle) = {p_rest:.4g} N must be "
                         "> 0: the damper must be pressed against the platforms at rest; raise "
                         "physics['excitation']['rotor_speed']")
    return sc


def frequency_range(sc: ScenarioParams) -> tuple[float, float]:
    """(low, high) of the accepted excitation frequencies, Hz (low open), as the envs accept."""
    return _frequency_range(sc.band)


@dataclass(frozen=True, eq=False)
class LinearSystem:
    """The linear part of the coupled model, as the HBM solver needs it (SI units)."""

    scenario: ScenarioParams
    mass: np.ndarray  # (n, n)
    stiffness: np.ndarray  # (n, n) blades only
    damping: np.ndarray  # (n, n)
    gap_matrix: np.ndarray  # (4, n)
    contact_stiffness: np.ndarray  # (4,) k_n, k_t, k_n, k_t
    contact_damping: np.ndarray  # (4,) c_n, c_t, c_n, c_t
    load_vectors: np.ndarray  # (n, 2)
    const_force: np.ndarray  # (n,)
    tangential_dof: int
    radial_dof: int
    tip_dofs: tuple
    root_dofs: tuple  # (w1_L, psi1_L, w1_R, psi1_R)
    root_stress_coefficients: np.ndarray  # (2,) Pa per (m, rad) of (w1, psi1)

    @property
    def n_dof(self) -> int:
        return self.mass.shape[0]


def linear_system(scenario: ScenarioParams) -> LinearSystem:
    """Read the assembled matrices of ``scenario`` (the only access to ``assemble``)."""
    a = _model.assemble(scenario)
    if hasattr(a, "_fields"):  # the named record of issue 17
        M, K, C, G = a.mass, a.stiffness, a.damping, a.gap_matrix
        kc, F, fc = a.contact_stiffness, a.load_vectors, a.const_force
        ud, vd, tips = a.tangential_dof, a.radial_dof, a.tip_dofs
    else:  # (M, K, C, G, kc, F, fc, platform_dofs, ud, vd, tips)
        M, K, C, G, kc, F, fc, _pdofs, ud, vd, tips = a
    d = scenario.damper
    cc = 2.0 * d.contact_damping_ratio * np.sqrt(np.asarray(kc, float) * d.mass)
    b = scenario.beam
    ne = scenario.n_elements
    ke = element_matrices(b, b.length / ne)[1]
    half_thickness = 0.5 * math.sqrt(12.0 * b.second_moment / b.area)
    coef = ke[1, 2:4] * half_thickness / b.second_moment
    return LinearSystem(
        scenario=scenario,
        mass=np.array(M, float),
        stiffness=np.array(K, float),
        damping=np.array(C, float),
        gap_matrix=np.array(G, float),
        contact_stiffness=np.array(kc, float),
        contact_damping=cc,
        load_vectors=np.array(F, float),
        const_force=np.array(fc, float),
        tangential_dof=int(ud),
        radial_dof=int(vd),
        tip_dofs=tuple(int(t) for t in tips),
        root_dofs=(0, 1, 2 * ne, 2 * ne + 1),
        root_stress_coefficients=coef,
    )
