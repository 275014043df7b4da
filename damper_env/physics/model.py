"""Assembly of the two-blade + cottage-roof damper model and its exact step matrices.

Degrees of freedom (``n = 4 * n_elements + 2``), all SI:
    q[0 : 2ne]        left blade, nodes 1..ne: (w_i [m], psi_i [rad])
    q[2ne : 4ne]      right blade, same layout
    q[4ne], q[4ne+1]  damper translation: tangential u_d [m], radial v_d [m]

Kinematics of the contacts (after Sanliturk, Ewins & Stanbridge 2001, seed eqs. 1-5).
Each platform is rigid and attached to its blade's platform node; its contact point sits
``platform_offset`` (a) from the blade axis, towards the damper, and moves by
(w, -psi * a) on the left blade and (w, +psi * a) on the right one. The left face of the
wedge makes angle beta_L with the tangential axis, its outward normal is
n_L = (-sin beta_L, cos beta_L) and its tangent t_L = (cos beta_L, sin beta_L); on the
right n_R = (sin beta_R, cos beta_R), t_R = (cos beta_R, -sin beta_R). The contact
gaps are linear in q:

    g = G q = (p_L, s_L, p_R, s_R),  p = (d - x_c) . n (penetration),  s = (d - x_c) . t

with d = (u_d, v_d). The contact forces are N = k_n p + c_n pdot on a closed face (0 when
open) and T = k_t (s - z) + c_t sdot while stuck, T = +-mu N while slipping, with z the
Coulomb slider of a Jenkins element.

Step scheme (chosen by measurement; see the README's physics section).
Within one substep each face is in one of four states, open, stick, slip+ or slip-, and
in each of the 16 combinations the whole model is *linear*: stick is a pair of springs
(k_n, k_t) with the slider z held, slip replaces the tangential spring by the force
+-mu k_n p, open removes both. Each combination is discretised exactly by a matrix
exponential of the augmented state (q, v, achieved actuator load, actuator command,
a constant 1 for the centrifugal and gravity loads, the sliders z, and the two blade
loads with their first-order-hold increments), so the blades' high modes and the stiff
damper-on-contact mode are stable and exact at any step. A substep is taken in the
combination of the previous one; if the end state violates it (a face opens, closes,
exceeds mu N, or its slider reverses) the substep is retaken from the start in the
combination the end state indicates, until it is consistent. When the combination
changes within a substep, the substep is halved (up to ``LEVELS`` = 3 times) so that the
transition is located to 1/8 of it; a face that still cycles between stick and slip in
the finest piece is taken as stuck for that piece. Contact dashpots (c = 2 zeta_c
sqrt(k m)) act in the closed normal and stuck tangential directions and suppress the
friction-induced flutter of the point-mass damper. Stick-slip transitions are thus
resolved to 1/8 of a substep (first order in time); everything else is exact up to the
first-order hold of the blade loads.

Tried first and rejected: the exact linear structure with *stuck, closed* contact
springs and the nonlinearity as four correction forces held first-order over the
substep, solved with the 4x4 step compliance of the gaps (a Schur complement). The
corrections must cancel a stiff spring whose fast response (omega h of about 11) a
first-order hold cannot represent, and the scheme went unstable at stick-slip
transitions. Fixed-step RK4 on the same equations needs a 1.7 us step, the stability
limit of the strongly damped high blade modes (see ``benchmarks/bench_physics.py``).

Energy ledger. Over each substep the work of the excitation and of the radial loads
are exact linear functionals of the augmented start state (integrals of the matrix
exponential), the material dissipation int v'Cv dt is an exact quadratic form
(computed once per combination by doubling), and the friction dissipation of each face
is the trapezoidal sum of T dz. So input = dissipated + change of stored energy closes
up to the trapezoidal rule on the slider motion.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np
import scipy.linalg

from .beam import cantilever_matrices
from .blas import single_blas_thread
from .params import GRAVITY, ScenarioParams, check_real

__all__ = ["DamperModel", "build_model", "pair_frequencies", "PairFrequencies", "Layout", "Assembly", "assemble",
           "STATE_TAIL", "AUGMENTED_TAIL", "BRAKE_TAIL"]


class StateTail(NamedTuple):
    """Where each entry of the state vector after (q, v, achieved load) sits, as an offset
    from ``nx`` = 2n + 1. The one definition of the state layout: ``Layout`` and the
    kernels of ``core`` (``core._kernel_layout``) read it."""

    z: int = 0  # sliders z_L, z_R, m
    time: int = 2  # s
    w_ext: int = 3  # cumulative input work, J
    d_mat: int = 4  # material dissipation, J
    d_fric: int = 5  # friction dissipation left, right, J
    status: int = 7  # face statuses left, right: 0 open, 1 stick, 2 slip+, 3 slip-
    unsettled: int = 9  # count of substeps whose state combination did not settle
    stored_ref: int = 10  # stored energy at reset, J
    w_act: int = 11  # work of the actuator's load since reset, J (part of the input work)
    size: int = 12  # the state's length is nx + size (+ BRAKE_TAIL.size with the brake)


class BrakeTail(NamedTuple):
    """The state's entries of the brake (``ScenarioParams.brake``), after ``StateTail``'s, and
    the augmented vector's one, after ``AugmentedTail``'s (offsets from the end of each)."""

    z: int = 0  # state: the brake's slider z_b, m (on the wedge's radial translation)
    status: int = 1  # state: 1 stick, 2 slip+ (outward), 3 slip-
    size: int = 2
    aug_z: int = 0  # augmented: z_b at the piece's start, m
    aug_size: int = 1


class AugmentedTail(NamedTuple):
    """Where each entry of the augmented step vector after the state's first ``nx`` entries
    sits, as an offset from ``nx``: the inputs that the exact step maps (``phi``) act on."""

    command: int = 0  # actuator command, N
    one: int = 1  # a constant 1 (centrifugal and gravity loads)
    z: int = 2  # sliders z_L, z_R at the piece's start, m
    load: int = 4  # blade loads left, right at the piece's start, N/m
    rate: int = 6  # their first-order-hold increments, N/(m s)
    size: int = 8  # the augmented vector's length is nx + size


#: the state's tail (``StateTail``) and the augmented vector's (``AugmentedTail``)
STATE_TAIL = StateTail()
AUGMENTED_TAIL = AugmentedTail()
BRAKE_TAIL = BrakeTail()


@dataclass(frozen=True)
class Layout:
    """Index layout of the float64 state vector of one simulation.

    ``state[0:n]`` q, ``state[n:2n]`` v, ``state[2n]`` (``load``) achieved actuator load (N),
    then from ``nx`` = 2n + 1 the entries of ``StateTail``: sliders z_L, z_R (m), time (s),
    cumulative input work W_ext, material dissipation, friction dissipation left and right
    (J), the face statuses (0 open, 1 stick, 2 slip+, 3 slip-), the count of substeps whose
    state combination did not settle, the stored energy at reset (J), and the work of the
    actuator's load since reset (J, part of the input work). Each ``StateTail`` name is an
    index attribute (``layout.time``; pairs give their first index), ``size`` the length.
    ``nz`` is the length of the augmented step vector (``AugmentedTail``). With ``brake`` the
    state and the augmented vector end with the brake's entries (``BrakeTail``):
    ``brake_z``, ``brake_status`` and ``aug_brake_z``; without it these are -1.
    """

    n: int
    brake: bool = False

    @property
    def nx(self) -> int:
        return 2 * self.n + 1

    @property
    def load(self) -> int:
        return 2 * self.n

    @property
    def nz(self) -> int:
        return self.nx + AUGMENTED_TAIL.size + (BRAKE_TAIL.aug_size if self.brake else 0)

    @property
    def brake_z(self) -> int:
        return self.nx + STATE_TAIL.size + BRAKE_TAIL.z if self.brake else -1

    @property
    def brake_status(self) -> int:
        return self.nx + STATE_TAIL.size + BRAKE_TAIL.status if self.brake else -1

    @property
    def aug_brake_z(self) -> int:
        return self.nx + AUGMENTED_TAIL.size + BRAKE_TAIL.aug_z if self.brake else -1


def _tail_index(name: str, offset: int) -> property:
    return property(lambda self: self.nx + offset, doc=f"index of ``{name}``: nx + {offset}")


for _name, _offset in STATE_TAIL._asdict().items():
    setattr(Layout, _name, _tail_index(_name, _offset))
del _name, _offset
Layout.size = property(lambda self: self.nx + STATE_TAIL.size + (BRAKE_TAIL.size if self.brake else 0),
                       doc="the state's length")


@dataclass(frozen=True, eq=False)
class DamperModel:
    """Assembled model and exact step matrices for one substep ``h`` (s).

    All arrays are float64 and read-only by convention. Build with ``build_model``.
    The per-combination arrays are indexed by ``4 * status_left + status_right``; with the
    brake (``scenario.brake``) they have 48 combinations, indexed by
    ``16 * (brake_status - 1) + 4 * status_left + status_right``.
    """

    scenario: ScenarioParams
    substep: float
    layout: Layout
    mass: np.ndarray  # (n, n) kg
    stiffness: np.ndarray  # (n, n) blades only, N/m
    damping: np.ndarray  # (n, n) Kelvin-Voigt, N s/m
    gap_matrix: np.ndarray  # G, (4, n)
    contact_stiffness: np.ndarray  # (k_n, k_t, k_n, k_t), N/m
    contact_damping: np.ndarray  # (c_n, c_t, c_n, c_t), N s/m
    load_vectors: np.ndarray  # (n, 2) consistent loads of 1 N/m on left / right blade
    const_force: np.ndarray  # (n,) centrifugal + gravity, N
    radial_dof: int
    tip_dofs: tuple
    platform_dofs: tuple  # (w_L, psi_L, w_R, psi_R)
    phi: np.ndarray  # (levels+1, 16, nx, nz) exact step maps, step h / 2**level
    work_rows: np.ndarray  # (levels+1, 16, 7, nz) exact work functionals over a step
    dissipation_forms: np.ndarray  # (levels+1, 16, nz, nz) int v'(C + C_contact)v dt
    #: the brake's (k_b, c_b, mu_b) (N/m, N s/m, -), or empty without the brake
    brake_constants: np.ndarray = field(default_factory=lambda: np.zeros(0))

    @property
    def n_dof(self) -> int:
        return self.layout.n

    @property
    def centrifugal_load(self) -> float:
        return self.scenario.centrifugal_load


def _gap_matrix(sc: ScenarioParams, n: int):
    ne = sc.n_elements
    d = sc.damper
    j = sc.platform_node - 1
    wl, pl = 2 * j, 2 * j + 1
    wr, pr = 2 * ne + 2 * j, 2 * ne + 2 * j + 1
    ud, vd = 4 * ne, 4 * ne + 1
    a = d.platform_offset
    bl, br = d.platform_angle_left, d.platform_angle_right
    G = np.zeros((4, n))
    # left contact point moves (w_L, -a psi_L); right one (w_R, +a psi_R)
    nl = (-math.sin(bl), math.cos(bl))
    tl = (math.cos(bl), math.sin(bl))
    nr = (math.sin(br), math.cos(br))
    tr = (math.cos(br), -math.sin(br))
    for row, (vec, side) in enumerate([(nl, "L"), (tl, "L"), (nr, "R"), (tr, "R")]):
        G[row, ud] += vec[0]
        G[row, vd] += vec[1]
        if side == "L":
            G[row, wl] -= vec[0]
            G[row, pl] -= vec[1] * (-a)
        else:
            G[row, wr] -= vec[0]
            G[row, pr] -= vec[1] * (+a)
    return G, (wl, pl, wr, pr), ud, vd


class Assembly(NamedTuple):
    """The assembled coupled system of ``assemble`` (SI units; read it by name)."""

    mass: np.ndarray  # M, (n, n) kg
    stiffness: np.ndarray  # K, (n, n) blades only, N/m
    damping: np.ndarray  # C, (n, n) Kelvin-Voigt, N s/m
    gap_matrix: np.ndarray  # G, (4, n): (p_L, s_L, p_R, s_R) = G q
    contact_stiffness: np.ndarray  # (k_n, k_t, k_n, k_t), N/m
    load_vectors: np.ndarray  # (n, 2) consistent loads of 1 N/m on left / right blade
    const_force: np.ndarray  # (n,) centrifugal + gravity, N
    platform_dofs: tuple  # (w_L, psi_L, w_R, psi_R)
    tangential_dof: int  # u_d, the damper's tangential translation
    radial_dof: int  # v_d, the damper's radial translation
    tip_dofs: tuple  # (w of the left tip, w of the right tip)


def assemble(sc: ScenarioParams) -> Assembly:
    """Assemble the mass, stiffness, damping, contact and load arrays of the coupled system."""
    ne = sc.n_elements
    mb, kb, fb = cantilever_matrices(sc.beam, ne)
    nb = 2 * ne
    n = 2 * nb + 2
    M = np.zeros((n, n))
    K = np.zeros((n, n))
    M[:nb, :nb] = mb
    M[nb : 2 * nb, nb : 2 * nb] = mb
    K[:nb, :nb] = kb
    K[nb : 2 * nb, nb : 2 * nb] = kb
    m_d = sc.damper.mass
    M[2 * nb, 2 * nb] = m_d
    M[2 * nb + 1, 2 * nb + 1] = m_d
    C = sc.material_loss * K
    G, pdofs, ud, vd = _gap_matrix(sc, n)
    d = sc.damper
    kc = np.array([d.normal_stiffness, d.tangential_stiffness] * 2)
    F = np.zeros((n, 2))
    F[:nb, 0] = fb
    F[nb : 2 * nb, 1] = fb
    ex = sc.excitation
    fc = np.zeros(n)
    fc[vd] = sc.centrifugal_load - m_d * GRAVITY * math.cos(ex.gravity_angle)
    fc[ud] = -m_d * GRAVITY * math.sin(ex.gravity_angle)
    tips = (nb - 2, 2 * nb - 2)
    return Assembly(mass=M, stiffness=K, damping=C, gap_matrix=G, contact_stiffness=kc, load_vectors=F,
                    const_force=fc, platform_dofs=pdofs, tangential_dof=ud, radial_dof=vd, tip_dofs=tips)


def _level_matrices(A: np.ndarray, Q: np.ndarray, tau: float, h: float, levels: int):
    """Exact (Phi, J0, J1, Je, Xq) for steps h / 2**l, l = 0..levels.

    J0 = int_0^s e^{At} dt, J1 = int_0^s t e^{At} dt, Je = int_0^s e^{-t/tau} e^{At} dt,
    Xq = int_0^s e^{A't} Q e^{At} dt, each for the step s of the level. They are built
    on a step small against every rate of A by Gauss quadrature and then doubled:
    J0(2s) = J0 + Phi J0, J1(2s) = J1 + Phi (J1 + s J0), Je(2s) = Je + e^{-s/tau} Phi Je,
    Xq(2s) = Xq + Phi' Xq Phi. (Van Loan's block exponential for Xq overflows here because
    the blades' high modes are strongly damped.)
    """
    rate = max(np.max(np.abs(np.linalg.eigvals(A))), 1.0 / tau, 1.0 / h)
    k = max(levels, int(math.ceil(math.log2(rate * h / 0.05))))
    s = h / 2**k
    # One exponential per Gauss node, shared by the four integrals: e^{(A - I/tau)t} is
    # e^{-t/tau} e^{At} since I commutes with A. (This once took 26 exponentials per
    # combination instead of 9, for the same matrices up to round-off; the build time
    # is dominated by them.)
    xg, wg = np.polynomial.legendre.leggauss(8)
    m = A.shape[0]
    j0 = np.zeros((m, m))
    j1 = np.zeros((m, m))
    je = np.zeros((m, m))
    xq = np.zeros_like(Q)
    for x, w in zip(xg, wg):
        t = 0.5 * (x + 1.0) * s
        E = scipy.linalg.expm(A * t)
        j0 += 0.5 * s * w * E
        j1 += 0.5 * s * w * t * E
        je += 0.5 * s * w * math.exp(-t / tau) * E
        xq += 0.5 * s * w * (E.T @ Q @ E)
    phi = scipy.linalg.expm(A * s)
    out = {}
    for i in range(k, -1, -1):
        if i <= levels:
            out[i] = (phi, j0, j1, je, 0.5 * (xq + xq.T))
        if i == 0:
            break
        j1 = j1 + phi @ (j1 + s * j0)
        j0 = j0 + phi @ j0
        je = je + math.exp(-s / tau) * phi @ je
        xq = xq + phi.T @ xq @ phi
        phi = phi @ phi
        s = 2.0 * s
    return [out[i] for i in range(levels + 1)]


def _mode_matrix(base, Minv, G, kc, cc, mu, sl: int, sr: int, n: int, iz: int):
    """System matrix and contact-dashpot velocity form for face statuses (sl, sr)."""
    A = base.copy()
    Cd = np.zeros((n, n))
    sv = slice(n, 2 * n)
    for f, st in enumerate((sl, sr)):
        gn, gt = G[2 * f], G[2 * f + 1]
        kn, kt = kc[2 * f], kc[2 * f + 1]
        cn, ct = cc[2 * f], cc[2 * f + 1]
        if st == 0:
            continue
        # normal spring and dashpot: N = kn p + cn pdot, force on q is -G_n' N
        A[sv, :n] -= Minv @ np.outer(gn, kn * gn)
        A[sv, sv] -= Minv @ np.outer(gn, cn * gn)
        Cd += np.outer(gn, cn * gn)
        if st == 1:
            # stuck: T = kt (s - z) + ct sdot about the held slider z
            A[sv, :n] -= Minv @ np.outer(gt, kt * gt)
            A[sv, sv] -= Minv @ np.outer(gt, ct * gt)
            A[sv, iz + f] += Minv @ (gt * kt)
            Cd += np.outer(gt, ct * gt)
        else:
            sg = 1.0 if st == 2 else -1.0
            # sliding: T = sg mu N
            A[sv, :n] -= Minv @ np.outer(gt, sg * mu * kn * gn)
            A[sv, sv] -= Minv @ np.outer(gt, sg * mu * cn * gn)
    return A, Cd


#: number of halvings of a substep used to locate stick/slip/contact transitions
LEVELS = 3


def build_model(scenario: ScenarioParams | None = None, substep: float = 5e-4) -> DamperModel:
    """Validate, assemble and discretise the model once for substep ``substep`` (s).

    Results are cached on (scenario, substep). Building computes 16 x 9 matrix
    exponentials and about 16 x 6 x 20 products of matrices of 8 n_elements + 11 rows;
    single-threaded, on one core of the project's machine: 0.1 s at 6 elements, 0.4 s at
    12, 1 s at 18 (see the env's docstring, Arguments, for the full table).
    """
    sc = scenario if scenario is not None else ScenarioParams()
    if not isinstance(sc, ScenarioParams):
        raise TypeError(f"scenario must be a ScenarioParams, got {type(sc).__name__}")
    h = check_real("substep", substep, 0.0, 0.01)
    return _build(sc, h)


@functools.lru_cache(maxsize=32)
def _build(sc: ScenarioParams, h: float) -> DamperModel:
    with single_blas_thread():
        return _build_matrices(sc, h)


def _build_matrices(sc: ScenarioParams, h: float) -> DamperModel:
    asm = assemble(sc)
    M, K, C, G, kc = asm.mass, asm.stiffness, asm.damping, asm.gap_matrix, asm.contact_stiffness
    F, fc, vd = asm.load_vectors, asm.const_force, asm.radial_dof
    n = M.shape[0]
    brake = sc.brake
    lay = Layout(n, brake is not None)
    nx, nz = lay.nx, lay.nz
    Minv = np.linalg.inv(M)
    tau = sc.actuator.time_constant if brake is None else brake.time_constant
    mu = sc.damper.friction_coefficient
    cc = 2.0 * sc.damper.contact_damping_ratio * np.sqrt(kc * sc.damper.mass)
    aug = AUGMENTED_TAIL
    iP, icmd, ione, iz, iff, irt = lay.load, nx + aug.command, nx + aug.one, nx + aug.z, nx + aug.load, nx + aug.rate
    base = np.zeros((nz, nz))
    base[:n, n : 2 * n] = np.eye(n)
    base[n : 2 * n, :n] = -Minv @ K
    base[n : 2 * n, n : 2 * n] = -Minv @ C
    if brake is None:  # the actuator's load pushes the wedge; the brake's clamp force does not
        base[n : 2 * n, iP] = Minv[:, vd]
    base[n : 2 * n, ione] = Minv @ fc
    base[n : 2 * n, iff : iff + 2] = Minv @ F
    base[iP, iP] = -1.0 / tau
    base[iP, icmd] = 1.0 / tau
    base[iff : iff + 2, irt : irt + 2] = np.eye(2)
    sv = slice(n, 2 * n)
    L = LEVELS
    n_comb = 16 if brake is None else 48
    phis = np.zeros((L + 1, n_comb, nx, nz))
    rows = np.zeros((L + 1, n_comb, 7, nz))
    quads = np.zeros((L + 1, n_comb, nz, nz))
    brake_constants = np.zeros(0) if brake is None else np.array(
        [brake.stiffness, 2.0 * brake.damping_ratio * math.sqrt(brake.stiffness * sc.damper.mass),
         brake.friction_coefficient])
    for k in range(n_comb):
        sb, sl, sr = 1 + k // 16, (k % 16) // 4, k % 4
        A, Cd = _mode_matrix(base, Minv, G, kc, cc, mu, sl, sr, n, iz)
        if brake is not None:
            _add_brake(A, Cd, Minv, brake_constants, sb, n, vd, iP, lay.aug_brake_z)
        Q = np.zeros((nz, nz))
        Q[sv, sv] = C + Cd
        # a sliding brake does not use its slider's augmented entry (the last): discretise
        # without it, so that the released brake's steps are those of the passive model,
        # bit for bit (the same matrix sizes give the same sums)
        m = nz - 1 if brake is not None and sb != 1 else nz
        for lv, (phi, j0, j1, je, xq) in enumerate(_level_matrices(A[:m, :m], Q[:m, :m], tau, h, L)):
            phis[lv, k, :, :m] = phi[:nx]
            rows[lv, k, 0:2, :m] = F.T @ j0[sv]
            rows[lv, k, 2:4, :m] = F.T @ j1[sv]
            rows[lv, k, 4, :m] = j0[n + vd]
            rows[lv, k, 5, :m] = je[n + vd]
            rows[lv, k, 6, :m] = fc @ j0[sv]
            quads[lv, k, :m, :m] = xq
    if not (np.all(np.isfinite(phis)) and np.all(np.isfinite(quads))):
        raise ValueError(f"substep={h!r} gives a non-finite step matrix")
    return DamperModel(
        scenario=sc,
        substep=h,
        layout=lay,
        mass=M,
        stiffness=K,
        damping=C,
        gap_matrix=G,
        contact_stiffness=kc,
        contact_damping=cc,
        load_vectors=F,
        const_force=fc,
        radial_dof=vd,
        tip_dofs=asm.tip_dofs,
        platform_dofs=asm.platform_dofs,
        phi=phis,
        work_rows=rows,
        dissipation_forms=quads,
        brake_constants=brake_constants,
    )


def _add_brake(A, Cd, Minv, constants, sb: int, n: int, vd: int, iP: int, izb: int) -> None:
    """Add the brake in status ``sb`` (1 stick, 2 slip+, 3 slip-) to a combination's system
    matrix ``A`` and dashpot form ``Cd``, in place. Stuck: the spring k_b to the held slider
    z_b (the augmented entry ``izb``) and its dashpot c_b on the wedge's radial translation;
    sliding outward (slip+) or inward: the force -+mu_b F_b, F_b the achieved clamp force (the
    state's ``load`` entry ``iP``, which follows the command through the lag)."""
    kb, cb, mub = constants
    sv = slice(n, 2 * n)
    if sb == 1:
        A[sv, vd] -= kb * Minv[:, vd]
        A[sv, n + vd] -= cb * Minv[:, vd]
        A[sv, izb] += kb * Minv[:, vd]
        Cd[vd, vd] += cb
    else:
        sg = 1.0 if sb == 2 else -1.0
        A[sv, iP] -= sg * mub * Minv[:, vd]


@dataclass(frozen=True)
class PairFrequencies:
    """Natural frequencies (Hz) of the blade pair: damper ``stuck`` and damper ``free`` (removed)."""

    stuck: np.ndarray
    free: np.ndarray


def pair_frequencies(scenario: ScenarioParams | None = None, n_modes: int = 4) -> PairFrequencies:
    """Natural frequencies (Hz) of the coupled pair with the damper stuck and removed.

    ``stuck``: both contacts closed and stuck (linear springs k_n, k_t), damper mass
    included. ``free``: the damper removed, i.e. two uncoupled identical blades, so each
    blade frequency appears twice.
    """
    sc = scenario if scenario is not None else ScenarioParams()
    asm = assemble(sc)
    M, K, G, kc = asm.mass, asm.stiffness, asm.gap_matrix, asm.contact_stiffness
    n = M.shape[0]
    if isinstance(n_modes, bool) or not isinstance(n_modes, int) or not 1 <= n_modes <= n - 2:
        raise ValueError(f"n_modes={n_modes!r} must be an integer in [1, {n - 2}]")
    Kc = K + G.T @ (kc[:, None] * G)
    ws = scipy.linalg.eigh(Kc, M, eigvals_only=True, subset_by_index=[0, n_modes - 1])
    nb = n - 2
    wf = scipy.linalg.eigh(K[:nb, :nb], M[:nb, :nb], eigvals_only=True, subset_by_index=[0, n_modes - 1])
    return PairFrequencies(stuck=np.sqrt(ws) / (2 * np.pi), free=np.sqrt(wf) / (2 * np.pi))
