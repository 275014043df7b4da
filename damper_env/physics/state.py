"""States of the model evaluated in numpy: the rest state, the excitation array, tips, contact
forces and the energy ledger (the compiled substeps that advance them are in ``core``)."""

from __future__ import annotations

import numpy as np

from .core import OPEN, SLIP_NEG, SLIP_POS, STICK
from .model import DamperModel

__all__ = ["excitation_array", "initial_state", "tip_displacement", "contact_forces", "energy_ledger",
           "stored_energy", "brake_force"]


def excitation_array(frequency, amplitude, phase_left, interblade_phase, n_env: int) -> np.ndarray:
    """Pack per-env excitation (omega rad/s, N/m, left phase rad, right phase rad), (n_env, 4)."""
    exc = np.empty((n_env, 4))
    exc[:, 0] = 2.0 * np.pi * np.broadcast_to(np.asarray(frequency, float), (n_env,))
    exc[:, 1] = np.broadcast_to(np.asarray(amplitude, float), (n_env,))
    ph = np.broadcast_to(np.asarray(phase_left, float), (n_env,))
    exc[:, 2] = ph
    exc[:, 3] = ph - np.broadcast_to(np.asarray(interblade_phase, float), (n_env,))
    return exc


def initial_state(model: DamperModel, actuator_load=0.0, n_env: int = 1) -> np.ndarray:
    """Static rest state(s), shape (n_env, layout.size).

    The blades are at rest; the damper sits in the static equilibrium under the
    centrifugal load, gravity and ``actuator_load`` (N, radial, already achieved), with
    relaxed tangential springs (sliders at the tangential gaps): the state reached when
    the load is applied slowly with some dither, and the frictionless wedge equilibrium.

    With the brake (``scenario.brake``) ``actuator_load`` is the achieved clamp force, which
    does not load the wedge: the brake's spring is relaxed (its slider at the wedge's radial
    position), stuck if the clamp force is positive and released (sliding) at 0.
    """
    lay = model.layout
    n = model.n_dof
    G = model.gap_matrix
    kc = model.contact_stiffness
    pa = np.broadcast_to(np.asarray(actuator_load, float), (n_env,))
    kn_only = kc.copy()
    kn_only[1::2] = 0.0
    Ks = model.stiffness + G.T @ (kn_only[:, None] * G)
    brake = lay.brake
    rhs = model.const_force[None, :] + (0.0 if brake else np.outer(pa, np.eye(n)[model.radial_dof]))
    q = np.linalg.solve(Ks, rhs.T).T
    states = np.zeros((n_env, lay.size))
    states[:, :n] = q
    states[:, lay.load] = pa
    g = q @ G.T
    if np.any(g[:, 0::2] < 0.0):
        raise ValueError(
            "radial load must keep both faces closed at rest; total radial load "
            f"{model.centrifugal_load + pa} N gives an open face"
        )
    states[:, lay.z] = g[:, 1]
    states[:, lay.z + 1] = g[:, 3]
    states[:, lay.status] = 1.0
    states[:, lay.status + 1] = 1.0
    if brake:
        if np.any(pa < 0.0):
            raise ValueError(f"actuator_load={pa.tolist()!r}: the brake's clamp force must be >= 0 N")
        states[:, lay.brake_z] = q[:, model.radial_dof]
        states[:, lay.brake_status] = np.where(pa > 0.0, STICK, SLIP_POS)
    states[:, lay.stored_ref] = stored_energy(model, states)
    return states


def tip_displacement(model: DamperModel, states) -> np.ndarray:
    """Tip displacement of (left, right) blade, m, shape (n_env, 2)."""
    return states[:, list(model.tip_dofs)]


def contact_forces(model: DamperModel, states):
    """(normal (n_env, 2), friction (n_env, 2), gaps (n_env, 4)) in N, N, m.

    Forces follow each face's current status (open, stick or slip), including the
    contact dashpots; gaps are (p_L, s_L, p_R, s_R).
    """
    lay = model.layout
    n = model.n_dof
    G = model.gap_matrix
    g = states[:, :n] @ G.T
    gv = states[:, n : 2 * n] @ G.T
    kc = model.contact_stiffness
    cc = model.contact_damping
    mu = model.scenario.damper.friction_coefficient
    status = states[:, lay.status : lay.status + 2]
    z = states[:, lay.z : lay.z + 2]
    closed = status != OPEN
    normal = np.where(closed, kc[0::2] * g[:, 0::2] + cc[0::2] * gv[:, 0::2], 0.0)
    stick = kc[1::2] * (g[:, 1::2] - z) + cc[1::2] * gv[:, 1::2]
    sign = np.where(status == SLIP_POS, 1.0, -1.0)
    friction = np.where(status == STICK, stick, np.where(closed, sign * mu * normal, 0.0))
    return normal, friction, g


def energy_ledger(model: DamperModel, states) -> dict:
    """Cumulative energy since reset, J: input, friction (n_env, 2), material, stored.

    ``stored`` is kinetic + blade strain + contact spring energy; ``input`` is the work
    of the excitation and of all radial loads (centrifugal, gravity, actuator) since
    reset, and ``stored`` is measured from its value at reset (so ``input`` equals
    ``material + friction.sum() + stored``). With the brake, ``input`` includes the brake's
    work on the wedge (never positive), and ``brake`` is its dissipation, minus that work.
    """
    lay = model.layout
    w_ext = states[:, lay.w_ext].copy()
    material = states[:, lay.d_mat].copy()
    friction = states[:, lay.d_fric : lay.d_fric + 2].copy()
    stored = stored_energy(model, states) - states[:, lay.stored_ref]
    out = {"input": w_ext, "friction": friction, "material": material, "stored": stored}
    if lay.brake:
        out["brake"] = -states[:, lay.w_act]
    return out


def stored_energy(model: DamperModel, states) -> np.ndarray:
    """Kinetic + blade strain + contact spring energy (and the brake spring's), J, shape (n_env,)."""
    n = model.n_dof
    lay = model.layout
    kc = model.contact_stiffness
    g = states[:, :n] @ model.gap_matrix.T
    closed = states[:, lay.status : lay.status + 2] != OPEN
    normal = np.where(closed, kc[0::2] * g[:, 0::2], 0.0)
    fr = kc[1::2] * (g[:, 1::2] - states[:, lay.z : lay.z + 2])
    q = states[:, :n]
    v = states[:, n : 2 * n]
    kin = 0.5 * np.einsum("ei,ij,ej->e", v, model.mass, v)
    strain = 0.5 * np.einsum("ei,ij,ej->e", q, model.stiffness, q)
    contact = 0.5 * (normal**2 / kc[0::2]).sum(1) + 0.5 * (fr**2 / kc[1::2]).sum(1)
    if lay.brake:
        eb = states[:, model.radial_dof] - states[:, lay.brake_z]
        contact = contact + 0.5 * model.brake_constants[0] * eb**2
    return kin + strain + contact


def brake_force(model: DamperModel, states) -> tuple[np.ndarray, np.ndarray]:
    """(force, status) of the brake, (n_env,) each: the force of the wedge on the brake, N
    (outward positive; the brake holds the wedge with minus this), and its status (1 stick,
    2 slip+ outward, 3 slip-). Stuck: k_b (v_d - z_b) + c_b v_d'; sliding: +-mu_b F_b."""
    lay = model.layout
    if not lay.brake:
        raise ValueError("brake_force: this model has no brake (ScenarioParams.brake is None)")
    kb, cb, mub = model.brake_constants
    n, vd = model.n_dof, model.radial_dof
    status = states[:, lay.brake_status]
    stuck = kb * (states[:, vd] - states[:, lay.brake_z]) + cb * states[:, n + vd]
    slip = mub * states[:, lay.load] * np.where(status == SLIP_POS, 1.0, np.where(status == SLIP_NEG, -1.0, 0.0))
    return np.where(status == STICK, stuck, slip), status.astype(np.int64)
