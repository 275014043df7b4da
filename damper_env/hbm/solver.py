"""Multi-harmonic balance of the blade pair with the wedge damper, condensed to the contacts.

Equations. The blades and the wedge are linear between the contacts:
M q'' + C q' + K q = f(t) - G' lambda(t), with f the blade excitation, the centrifugal and
gravity loads and the achieved actuator load on the wedge's radial DOF, and
lambda = (N_L, T_L, N_R, T_R) the face forces, functions of the gaps g = G q = (p_L, s_L,
p_R, s_R) and their rates. Split lambda into the closed, stuck springs and dashpots and a
remainder, lambda = k_c g + c_c g' + f_nl. The stuck linear system
(K_s = K + G' k_c G, C_s = C + G' c_c G) has the receptance H_s(w) = (K_s - w^2 M + i w C_s)^-1,
non-singular at w = 0 (the wedge is held by its springs), so for each harmonic k of the
excitation frequency w

    g_k = G H_s(k w) f_k - G H_s(k w) G' f_nl,k.

The unknowns are the gap harmonics only, 4 (2H + 1) reals (H harmonics), and the residual

    R(X) = X - X_lin + R_c f_nl(X) = 0,      R_c = G H_s G' (4 x 4 per harmonic),

is solved by Newton's method with the analytic Jacobian I + R_c d f_nl / dX of
``aft.face_forces``. In stick f_nl is a constant (the slider), so a stuck face contributes
the identity: the stuck damper's solution is X_lin - R_c f_nl(sliders), the linear
frequency-domain solution about the seated sliders, and every solve starts there.

The actuator. The schedule P(theta) is clipped to [0, max_load] on a fine grid as the env
clips each command, its harmonics are taken, and the achieved load is the command
minus the passive load passed through the env's two linear filters: the zero-order hold
of the 1 ms control loop, (1 - exp(-s h)) / (s h), and the actuator lag 1 / (1 + s tau),
at s = i k w. The hold is exact for the periodic part of the held signal; the env's
sampling also leaves components at 1 kHz +- k f, which the HBM omits.

The hold also leaves a ripple at 1 kHz on the load (``_hold_ripple``), not periodic in the
excitation period: it enters as a dither of each face's friction limit and as its own
work on the wedge (``_ripple_power``).

Where it differs from the time integrator (``benchmarks/hbm_crosscheck.py``):

* the slider of a face that sticks throughout the steady state: every slider of an
  interval gives a periodic solution, and the env's start transient picks one. The HBM
  picks by a rule (``_solve_one``); started on the HBM's orbit, the time integrator stays
  on it within 0.1 % (passive), so the differences at the settled start (passive up to
  1.3 % off peak, the tuned law up to 3 %) are that history;
* the 1 ms hold: its ripple modelled as a dither leaves 0.5-0.8 % (0.1 % with a 0.1 ms hold);
* the env's slider in slip sits at s -+ w, ours at y -+ w (``aft``): a force jump of
  c_t sdot when a face sticks again, which we do not have;
* harmonics: 0.06 % at H = 7; the env's first-order hold of the excitation on 0.5 ms
  substeps and its stick-slip location to 1/8 substep: below 0.1 %.

Continuation (``frequency_response``): along increasing frequency, a secant predictor
from the two previous solutions, with the step halved where Newton fails. Plain
continuation in frequency suffices here because the friction-damped response of this
pair is single-valued in frequency (no turning points): at every converged point
``PeriodicSolution.jacobian_sign`` (the sign of det dR/dX) is recorded, and a fold
between two grid points would flip it; it stays +1 along every sweep of the
cross-check (``benchmarks/hbm_crosscheck.py``).

Limits. No stability analysis: the HBM returns a periodic solution, not necessarily the one
the time integrator settles to where several coexist. Seen at friction coefficients near
tan(beta) = 1 (the wedge's self-locking limit), where at 23.8 and 27.3 Hz the solution found
is not the one time marching reaches; none seen at the default mu = 0.3.
"""

from __future__ import annotations

import dataclasses
import functools
import math

import numpy as np

from ..physics.params import ScenarioParams, check_real
from ._adapter import LinearSystem, frequency_range, linear_system, scenario_for
from .aft import Basis, FaceLaw, face_forces

__all__ = [
    "PeriodicSolution",
    "steady_state",
    "frequency_response",
    "DEFAULT_HARMONICS",
    "DEFAULT_SAMPLES",
    "OPEN_SAMPLES",
    "CONTROL_HOLD",
]

#: default number of harmonics (from the convergence study, ``benchmarks/hbm_convergence.py``)
DEFAULT_HARMONICS = 7
#: default AFT samples per period
DEFAULT_SAMPLES = 256
#: samples per period used when a face opens somewhere in the period (and ``samples`` is not given)
OPEN_SAMPLES = 1024
#: zero-order hold of the schedule in the env's inner loop, s (``per_cycle.CONTROL_PERIOD``)
CONTROL_HOLD = 1.0e-3
#: largest number of harmonics / samples accepted
MAX_HARMONICS = 64
MAX_SAMPLES = 1 << 16
#: samples of the schedule used to take the harmonics of the clipped load
SCHEDULE_SAMPLES = 4096
#: relative tolerance of Newton's method on the gap harmonics (infinity norm)
TOLERANCE = 1e-10
#: accepted relative residual when a face opens (the dashpot's jump at closing, see ``_solve_anchored``)
OPEN_TOLERANCE = 1e-5
MAX_ITERATIONS = 40
#: Newton gives up when the residual fell by less than 10 % over this many iterations
STALL = 8


# ----------------------------------------------------------------------------- result
@dataclasses.dataclass(frozen=True, eq=False)
class PeriodicSolution:
    """Steady periodic response of the blade pair at one excitation frequency (SI units).

    theta = omega t is the left blade's excitation phase (its load is A cos theta).

    Attributes:
        frequency: excitation frequency, Hz.
        damper_mass: kg.
        tip_amplitude: (2,) half the peak-to-peak of the absolute left / right tip over the
            period, m, rebuilt in time from the harmonics.
        tip_amplitude_range: (2, 2) [min, max] of each tip amplitude over the stuck family, m:
            where a face never slips, its mean slider depends on history and every slider in
            an interval gives a periodic solution (``aft``); this is the spread of those
            (both equal to ``tip_amplitude`` when no face sticks throughout).
        root_stress_amplitude: (2,) half the peak-to-peak of each blade's root bending stress, Pa.
        friction_energy_per_cycle: (2,) energy dissipated by each face's slider per period, J.
        actuator_work_per_cycle: work of the actuator's achieved load on the wedge per period,
            J (0 for the passive damper; negative when the actuator absorbs energy).
        mean_radial_load: mean total radial load on the wedge (own load + actuator), N.
        converged: Newton's method met the tolerance.
        harmonics, samples: H and the AFT samples N per period.
        residual: final infinity norm of the residual relative to that of the solution.
        iterations: Newton iterations taken.
        jacobian_sign: sign of det dR/dX at the solution (a fold in frequency flips it).
        gap_harmonics: (4, 2H+1) coefficients of (p_L, s_L, p_R, s_R), m.
        dof_harmonics: (n, 2H+1) coefficients of every DOF q (the env's state layout q[0:n]).
        actuator_harmonics: (2H+1,) of the achieved actuator load beyond the passive load, N.
        tip_dofs, root_dofs: indices of the tips and of the root nodes' (w1, psi1) in q.
        contact: the contact states over the period, at the N AFT samples: ``theta`` (N,),
            ``normal`` and ``friction`` (2, N) N, ``status`` (2, N) (0 open, 1 stick,
            2 slip+, 3 slip-, as the env), ``penetration`` and ``tangential_gap`` (2, N) m,
            ``slider`` (2, N) m, ``radial_load`` (N,) total achieved radial load, N;
            ``stuck_family`` (2,) bool: the face never slips (its slider is one of an
            interval, see ``aft``), ``slider_interval`` (2, 2) that interval (NaN if none),
            ``anchor`` (2,) the slider the choice started from.
    """

    frequency: float
    damper_mass: float
    tip_amplitude: np.ndarray
    tip_amplitude_range: np.ndarray
    root_stress_amplitude: np.ndarray
    friction_energy_per_cycle: np.ndarray
    actuator_work_per_cycle: float
    mean_radial_load: float
    converged: bool
    harmonics: int
    samples: int
    residual: float
    iterations: int
    jacobian_sign: int
    gap_harmonics: np.ndarray
    dof_harmonics: np.ndarray
    actuator_harmonics: np.ndarray
    contact: dict
    tip_dofs: tuple
    root_dofs: tuple
    stress_coefficients: np.ndarray = dataclasses.field(repr=False, default=None)

    @property
    def max_tip_amplitude(self) -> float:
        """The larger blade's tip amplitude, m (the evaluation's metric)."""
        return float(np.max(self.tip_amplitude))

    def tips(self, theta) -> np.ndarray:
        """Absolute (left, right) tip displacement at the phases ``theta``, m, shape (2, len)."""
        th = np.atleast_1d(np.asarray(theta, float))
        return _evaluate(self.dof_harmonics[list(self.tip_dofs)], th)

    def root_stress(self, theta) -> np.ndarray:
        """(left, right) root bending stress at the phases ``theta``, Pa, shape (2, len)."""
        q = _evaluate(self.dof_harmonics[list(self.root_dofs)], np.atleast_1d(np.asarray(theta, float)))
        c = self.stress_coefficients
        return np.stack([c[0] * q[0] + c[1] * q[1], c[0] * q[2] + c[1] * q[3]])

    def displacements(self, theta) -> np.ndarray:
        """Every DOF q at the phases ``theta``, shape (n, len), m or rad."""
        return _evaluate(self.dof_harmonics, np.atleast_1d(np.asarray(theta, float)))

    def velocities(self, theta) -> np.ndarray:
        """dq/dt at the phases ``theta``, shape (n, len)."""
        X = self.dof_harmonics
        H = (X.shape[1] - 1) // 2
        k = np.arange(1, H + 1)
        d = np.zeros_like(X)
        d[:, 1::2] = X[:, 2::2] * k
        d[:, 2::2] = -X[:, 1::2] * k
        return 2.0 * np.pi * self.frequency * _evaluate(d, np.atleast_1d(np.asarray(theta, float)))


def _evaluate(coef, theta):
    H = (coef.shape[-1] - 1) // 2
    k = np.arange(1, H + 1)
    return coef[..., :1] + coef[..., 1::2] @ np.cos(np.outer(k, theta)) + coef[..., 2::2] @ np.sin(np.outer(k, theta))


# --------------------------------------------------------------------- complex helpers
def _to_complex(X):
    """(..., 2H+1) real coefficients -> (..., H+1) complex amplitudes Z_k = a_k - i b_k."""
    Z = np.empty(X.shape[:-1] + ((X.shape[-1] + 1) // 2,), complex)
    Z[..., 0] = X[..., 0]
    Z[..., 1:] = X[..., 1::2] - 1j * X[..., 2::2]
    return Z


def _to_real(Z):
    X = np.empty(Z.shape[:-1] + (2 * Z.shape[-1] - 1,))
    X[..., 0] = Z[..., 0].real
    X[..., 1::2] = Z[..., 1:].real
    X[..., 2::2] = -Z[..., 1:].imag
    return X


def _real_operator(Rk):
    """Real matrix (m nc, m' nc) of the per-harmonic complex operators Rk (H+1, m, m')."""
    H = Rk.shape[0] - 1
    m, mp = Rk.shape[1:]
    nc = 2 * H + 1
    L = np.zeros((m, nc, mp, nc))
    L[:, 0, :, 0] = Rk[0].real
    for k in range(1, H + 1):
        a, b = 2 * k - 1, 2 * k
        hr, hi = Rk[k].real, Rk[k].imag
        L[:, a, :, a] = hr
        L[:, a, :, b] = hi
        L[:, b, :, a] = -hi
        L[:, b, :, b] = hr
    return L.reshape(m * nc, mp * nc)


# ----------------------------------------------------------------------------- problem
@dataclasses.dataclass(frozen=True, eq=False)
class _Statics:
    """Stuck linear operators of one scenario that do not depend on the frequency."""

    ls: LinearSystem
    Ks: np.ndarray
    Cs: np.ndarray
    rhs: np.ndarray  # (n, 4 + 3) G', then left load, right load, radial unit force
    z_anchor: np.ndarray  # (2,) seated sliders
    laws: tuple
    f_c: float  # passive radial load, N


@functools.lru_cache(maxsize=32)
def _statics(sc: ScenarioParams) -> _Statics:
    ls = linear_system(sc)
    G, kc, cc = ls.gap_matrix, ls.contact_stiffness, ls.contact_damping
    n = ls.n_dof
    Ks = ls.stiffness + G.T @ (kc[:, None] * G)
    Cs = ls.damping + G.T @ (cc[:, None] * G)
    e_r = np.zeros(n)
    e_r[ls.radial_dof] = 1.0
    rhs = np.column_stack([G.T, ls.load_vectors, e_r])
    # seated state (env's core.initial_state): normal springs only, sliders at the gaps
    kn_only = kc.copy()
    kn_only[1::2] = 0.0
    q0 = np.linalg.solve(ls.stiffness + G.T @ (kn_only[:, None] * G), ls.const_force)
    g0 = G @ q0
    d = sc.damper
    laws = tuple(FaceLaw(kc[2 * f], kc[2 * f + 1], cc[2 * f], cc[2 * f + 1], d.friction_coefficient)
                 for f in range(2))
    return _Statics(ls, Ks, Cs, rhs, np.array([g0[1], g0[3]]), laws,
                    float(ls.const_force[ls.radial_dof]))


@functools.lru_cache(maxsize=8)
def _basis(H: int, N: int) -> Basis:
    return Basis.build(H, N)


@functools.lru_cache(maxsize=64)
def _operators(st: _Statics, omega: float, H: int):
    """Stuck receptances per harmonic: gaps and DOFs per unit gap force and per load, and
    the real operator of G H_s G' (cached: the family's end solves reuse them)."""
    ls = st.ls
    n = ls.n_dof
    Rgg = np.empty((H + 1, 4, 4), complex)
    RgF = np.empty((H + 1, 4, 3), complex)
    Rog = np.empty((H + 1, n, 4), complex)
    RoF = np.empty((H + 1, n, 3), complex)
    for k in range(H + 1):
        wk = k * omega
        Z = np.linalg.solve(st.Ks - wk * wk * ls.mass + 1j * wk * st.Cs, st.rhs)
        gz = ls.gap_matrix @ Z
        Rgg[k], RgF[k] = gz[:, :4], gz[:, 4:]
        Rog[k], RoF[k] = Z[:, :4], Z[:, 4:]
    return Rgg, RgF, Rog, RoF, _real_operator(Rgg)


#: points per period on which the tips and root stresses are rebuilt for their peak-to-peak
OUTPUT_SAMPLES = 2048


class _Problem:
    """The condensed HBM residual at one frequency."""

    def __init__(self, st: _Statics, omega: float, H: int, N: int, amplitude: float, ibp: float,
                 actuator: np.ndarray | None, anchor: np.ndarray | None = None, ripple=None):
        self.st = st
        self.anchor = st.z_anchor if anchor is None else np.asarray(anchor, float)
        self.omega = omega
        self.H = H
        self.basis = _basis(H, N)
        ls = st.ls
        M = ls.mass
        G = ls.gap_matrix
        Rgg, RgF, Rog, RoF, L = _operators(st, omega, H)
        # forcing per harmonic: (left load, right load, radial force) complex amplitudes
        fk = np.zeros((H + 1, 3), complex)
        fk[1, 0] = amplitude
        fk[1, 1] = amplitude * np.exp(-1j * ibp)
        fk[0, 2] = st.f_c  # the passive radial load; the small tangential gravity below
        self.p_act = np.zeros(H + 1, complex) if actuator is None else actuator
        fk[:, 2] += self.p_act
        glin = np.einsum("kij,kj->ki", RgF, fk)
        olin = np.einsum("kij,kj->ki", RoF, fk)
        # the constant loads other than the radial one (gravity's tangential component)
        rest = ls.const_force.copy()
        rest[ls.radial_dof] = 0.0
        if np.any(rest):
            z0 = np.linalg.solve(st.Ks, rest)
            glin[0] += G @ z0
            olin[0] += z0
        self.X_lin = _to_real(glin.T)  # (4, nc)
        self.O_lin = _to_real(olin.T)  # (n, nc)
        self.Rgg = Rgg
        self.Rog = Rog
        self.L = L
        self.nc = 2 * H + 1
        # the stuck solution about the anchored sliders (f_nl = -k_t z, a constant): the start
        f0 = np.zeros((4, self.nc))
        f0[1::2, 0] = -ls.contact_stiffness[1::2] * self.anchor
        self.X_stuck = self.X_lin - (L @ f0.ravel()).reshape(4, self.nc)
        self.dither = None
        self.ripple_work = 0.0
        if ripple is not None:  # (hold s, ripple per unit command slope, command slope on the grid)
            hold, kappa, slope = ripple
            W = 2.0 * np.pi / hold
            A = st.Ks - W * W * M + 1j * W * st.Cs
            gp = G @ np.linalg.solve(A, st.rhs[:, 6])  # gaps per N of radial load at the ripple's rate
            kc, cc = ls.contact_stiffness, ls.contact_damping
            mu = self.st.laws[0].mu
            dw = np.abs(mu * (kc[0::2] + 1j * W * cc[0::2]) * gp[0::2] / kc[1::2])  # band half-width per N
            r = kappa * np.abs(slope(self.basis.theta))
            self.dither = [(dw[f] * r, dw[f] * r) for f in range(2)]
            # the ripple's own work on the wedge, per period of the excitation
            sq = np.mean(slope(self.basis.theta) ** 2)
            self.ripple_work = 2.0 * np.pi / omega * sq * _ripple_power(st, hold, ls.scenario.actuator.time_constant)

    def forces(self, X, jacobian=True):
        res = []
        for f, law in enumerate(self.st.laws):
            res.append(face_forces(law, self.basis, self.omega, X[2 * f], X[2 * f + 1], self.anchor[f],
                                   jacobian, None if self.dither is None else self.dither[f]))
        return res

    def residual(self, X, jacobian=True):
        nc = self.nc
        faces = self.forces(X, jacobian)
        fnl = np.empty((4, nc))
        for f, r in enumerate(faces):
            fnl[2 * f] = r["fN"]
            fnl[2 * f + 1] = r["fT"]
        R = X - self.X_lin + (self.L @ fnl.ravel()).reshape(4, nc)
        if not jacobian:
            return R, None, faces
        Jn = np.zeros((4 * nc, 4 * nc))
        for f, r in enumerate(faces):
            ip, is_ = 2 * f * nc, (2 * f + 1) * nc
            Jn[ip : ip + nc, ip : ip + nc] = r["dfN_dP"]
            Jn[is_ : is_ + nc, ip : ip + nc] = r["dfT_dP"]
            Jn[is_ : is_ + nc, is_ : is_ + nc] = r["dfT_dS"]
        J = self.L @ Jn
        J[np.diag_indices_from(J)] += 1.0
        return R, J, faces

    def outputs(self, X, faces):
        nc = self.nc
        fnl = np.empty((4, nc))
        for f, r in enumerate(faces):
            fnl[2 * f] = r["fN"]
            fnl[2 * f + 1] = r["fT"]
        Zf = _to_complex(fnl)  # (4, H+1)
        Zo = np.einsum("kij,jk->ik", self.Rog, Zf)
        return self.O_lin - _to_real(Zo)


def _newton(prob: _Problem, X0, tol=TOLERANCE, maxit=MAX_ITERATIONS):
    """Damped Newton; returns (X, converged, relative residual, iterations, J, faces).

    Converged: the residual's infinity norm is below ``tol`` times the largest gap
    harmonic, or, once a face opens somewhere in the period, below ``OPEN_TOLERANCE`` with
    no halving of it over the last three iterations (the floor of the dashpot's jump).
    """
    X = X0.copy()
    R, J, faces = prob.residual(X)
    r = np.abs(R).max()
    scale = max(np.abs(X).max(), 1e-12)
    it = 0
    history = [r / scale]

    def opened(fs):
        return any((f["status"] == 0).any() for f in fs)

    while it < maxit and r > tol * scale:
        if len(history) > 3 and history[-1] <= OPEN_TOLERANCE and history[-1] > 0.5 * history[-4] and opened(faces):
            return X, True, float(history[-1]), it, J, faces
        if len(history) > STALL and history[-1] > 0.9 * history[-1 - STALL]:
            break  # no progress: leave it to the restarts
        it += 1
        try:
            dX = np.linalg.solve(J, -R.ravel()).reshape(X.shape)
        except np.linalg.LinAlgError:
            dX = np.linalg.lstsq(J, -R.ravel(), rcond=None)[0].reshape(X.shape)
        t = 1.0
        r2 = np.linalg.norm(R)
        while True:  # backtracking on the 2-norm of the residual
            Xt = X + t * dX
            Rt, Jt, ft = prob.residual(Xt)
            if np.linalg.norm(Rt) < (1.0 - 1e-4 * t) * r2 or t < 1.0 / 64:
                break
            t *= 0.5
        X, R, J, faces, r = Xt, Rt, Jt, ft, np.abs(Rt).max()
        scale = max(np.abs(X).max(), 1e-12)
        history.append(r / scale)
    rel = float(r / scale)
    return X, bool(r <= tol * scale or (rel <= OPEN_TOLERANCE and opened(faces))), rel, it, J, faces


def _polish(prob: _Problem, X0):
    """Levenberg-Marquardt (MINPACK, analytic Jacobian) from X0, for a residual Newton could
    not bring down (an opening face); returns the same tuple as ``_newton``."""
    import scipy.optimize

    scale = max(np.abs(X0).max(), 1e-12)
    fun = lambda x: prob.residual(x.reshape(X0.shape), False)[0].ravel() / scale  # noqa: E731
    jac = lambda x: prob.residual(x.reshape(X0.shape))[1] / scale  # noqa: E731
    out = scipy.optimize.root(fun, X0.ravel(), jac=jac, method="lm")
    X = out.x.reshape(X0.shape)
    R, J, faces = prob.residual(X)
    r = float(np.abs(R).max() / max(np.abs(X).max(), 1e-12))
    return X, r <= TOLERANCE, r, int(out.nfev), J, faces


# ------------------------------------------------------------------------ input checks
def _check_int(name, value, low, high, extra=""):
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
        raise ValueError(f"{name}={value!r} must be an int in [{low}, {high}]{extra}")
    if not low <= value <= high:
        raise ValueError(f"{name}={value!r} is outside the allowed range [{low}, {high}]{extra}")
    return int(value)


def _scenario(damper_mass, excitation_amplitude, physics, semi_active: bool = False) -> ScenarioParams:
    """The env's scenario for these arguments (``_adapter.scenario_for``)."""
    del semi_active  # the passive and the semi-active envs build the same scenario
    return scenario_for(damper_mass, excitation_amplitude, physics)


def _check_schedule(schedule, max_load: float, H: int):
    """Validated (mean, cos (m,), sin (m,), hold) of a schedule dict."""
    keys = {"mean", "cos", "sin", "hold"}
    allowed = ("None (the passive damper) or a dict {'mean': P0, 'cos': [c1, ...], 'sin': [s1, ...]} in N "
               "(optional 'hold': the zero-order hold of the command in s, default 1e-3 as the env's 1 ms "
               "loop, 0 for a continuous schedule)")
    if not isinstance(schedule, dict) or "mean" not in schedule or not set(schedule) <= keys:
        raise ValueError(f"schedule={schedule!r} must be {allowed}")
    mean = check_real("schedule['mean']", schedule["mean"], 0.0, max_load, low_open=False)
    out = []
    for key in ("cos", "sin"):
        v = schedule.get(key, ())
        if isinstance(v, (str, bytes, dict)) or not hasattr(v, "__len__"):
            raise ValueError(f"schedule[{key!r}]={v!r} must be a sequence of amplitudes in N, harmonics 1, 2, ...")
        out.append(np.array([check_real(f"schedule[{key!r}][{i}]", x, -max_load, max_load, low_open=False)
                             for i, x in enumerate(v)], float))
    m = max(out[0].size, out[1].size)
    if m > H:
        raise ValueError(f"schedule has {m} harmonics but harmonics={H}: the HBM needs at least as many "
                         "harmonics as the schedule")
    c = np.zeros(m)
    s = np.zeros(m)
    c[: out[0].size] = out[0]
    s[: out[1].size] = out[1]
    hold = check_real("schedule['hold']", schedule.get("hold", CONTROL_HOLD), 0.0, 0.02, low_open=False)
    return mean, c, s, hold


#: model the normal-load ripple of the schedule's zero-order hold as a friction dither (see ``_hold_ripple``)
HOLD_DITHER = True


@functools.lru_cache(maxsize=16)
def _ripple_power(st: _Statics, hold: float, tau: float, terms: int = 40) -> float:
    """Mean power of the hold's ripple on the wedge per (N/s)^2 of command slope, W s^2 / N^2.

    The held command minus the smooth one is, per unit slope, the sawtooth
    sum_m (h / (pi m)) sin(2 pi m t / h) (mean -h / 2: the hold's delay); through the lag
    each term is divided by 1 + i m W tau (W = 2 pi / h), and a radial force of amplitude
    f at m W does the mean work -m W Im(H_rr) |f|^2 / 2 on the wedge, H_rr its radial
    receptance in the stuck linear system. The actuator's work per excitation period is
    then T mean(P'^2) times this sum; it goes into the contact dashpots and the blades.
    """
    ls = st.ls
    W = 2.0 * np.pi / hold
    e_r = st.rhs[:, 6]
    total = 0.0
    for m in range(1, terms + 1):
        wm = m * W
        h_rr = e_r @ np.linalg.solve(st.Ks - wm * wm * ls.mass + 1j * wm * st.Cs, e_r)
        amp2 = (hold / (np.pi * m)) ** 2 / (1.0 + (wm * tau) ** 2)
        total += 0.5 * wm * (-h_rr.imag) * amp2
    return total


def _hold_ripple(sched, omega, max_load, tau):
    """(hold, kappa, slope(theta)) of the ripple the zero-order hold leaves on the load, or None.

    Within each hold period h the held command differs from the smooth one by a ramp of
    slope -P'(t) (P' the command's rate), a sawtooth at 1/h whose mean is the half-period
    delay already in the hold's transfer function. Through the actuator lag tau this ramp
    becomes a periodic ripple of half peak-to-peak kappa |P'| (kappa from the lag's exact
    periodic response to a unit ramp reset every h: 0.18 ms per N/s at h = 1 ms, tau =
    0.3 ms). It is not periodic in the excitation period, so the HBM cannot carry it; on a
    face it is a fast dither of the normal load, and the slider, which only moves at the
    narrowest band, sees the friction limit of the ripple's troughs: mu (N - rho). ``rho``,
    the normal-force ripple of each face, is kappa |P'| times the face's normal-force
    response per newton of radial load at the ripple's rate 2 pi / h.
    """
    mean, c, s, hold = sched
    if hold <= 0.0 or c.size == 0 or not HOLD_DITHER:
        return None
    t = np.linspace(0.0, hold, 2001)
    y = tau - t - hold * np.exp(-t / tau) / -np.expm1(-hold / tau)
    kappa = 0.5 * (y.max() - y.min())
    k = np.arange(1, c.size + 1)

    def slope(theta):
        P = mean + np.cos(np.outer(theta, k)) @ c + np.sin(np.outer(theta, k)) @ s
        dP = omega * (np.cos(np.outer(theta, k)) @ (k * s) - np.sin(np.outer(theta, k)) @ (k * c))
        return np.where((P > 0.0) & (P < max_load), dP, 0.0)

    return hold, kappa, slope


def _actuator_harmonics(sched, omega, H, f_c, max_load, tau):
    """Complex harmonics (H+1,) of the achieved actuator load (beyond the passive load), N."""
    mean, c, s, hold = sched
    th = 2.0 * np.pi * np.arange(SCHEDULE_SAMPLES) / SCHEDULE_SAMPLES
    P = np.full(th.size, mean)
    for k in range(c.size):
        P += c[k] * np.cos((k + 1) * th) + s[k] * np.sin((k + 1) * th)
    cmd = np.clip(P, 0.0, max_load) - f_c
    spec = np.fft.rfft(cmd)[: H + 1] / th.size
    Z = np.empty(H + 1, complex)
    Z[0] = spec[0].real
    Z[1:] = 2.0 * spec[1:]  # Re(Z e^{ik theta}) convention
    sk = 1j * omega * np.arange(H + 1)
    filt = 1.0 / (1.0 + sk * tau)
    if hold > 0.0:
        x = sk[1:] * hold
        filt[1:] *= (1.0 - np.exp(-x)) / x
    return Z * filt


# ------------------------------------------------------------------------- public API
def _setup(frequency, damper_mass, excitation_amplitude, physics, schedule, harmonics, samples):
    sc = _scenario(damper_mass, excitation_amplitude, physics, schedule is not None)
    H = DEFAULT_HARMONICS if harmonics is None else _check_int("harmonics", harmonics, 1, MAX_HARMONICS)
    if samples is None:
        N = max(DEFAULT_SAMPLES, 1 << int(math.ceil(math.log2(16 * (2 * H + 1)))))
        user_n = False
    else:
        N = _check_int("samples", samples, 4 * H, MAX_SAMPLES, f" (at least 4 x harmonics = {4 * H})")
        user_n = True
    sched = None if schedule is None else _check_schedule(schedule, sc.actuator.max_load, H)
    lo, hi = frequency_range(sc)
    freqs = frequency if isinstance(frequency, list) else [frequency]
    name = "frequencies[{}]" if isinstance(frequency, list) else "frequency"
    checked = [check_real(name.format(i), f, lo, hi) for i, f in enumerate(freqs)]
    return sc, H, N, user_n, sched, checked


def _pad(X, H):
    """Gap harmonics X (4, 2h+1) extended (with zeros) or cut to H harmonics."""
    out = np.zeros((X.shape[0], 2 * H + 1))
    m = min(X.shape[1], out.shape[1])
    out[:, :m] = X[:, :m]
    return out


def _solve_anchored(sc, st, f, H, N, user_n, sched, X0=None, anchor=None, quick=False):
    """Solve at f Hz with the slider anchors ``anchor`` (None: seated) from the guess X0
    (None: from a one-harmonic solution, which itself starts from the stuck linear one),
    with restarts that ramp the excitation level."""
    omega = 2.0 * math.pi * f
    ex = sc.excitation
    act = ripple = None
    if sched is not None:
        act = _actuator_harmonics(sched, omega, H, st.f_c, sc.actuator.max_load, sc.actuator.time_constant)
        ripple = _hold_ripple(sched, omega, sc.actuator.max_load, sc.actuator.time_constant)

    def problem(h, n, frac=1.0):
        a = None if act is None else act[: h + 1]
        return _Problem(st, omega, h, n, frac * ex.amplitude, ex.interblade_phase, a, anchor, ripple)

    prob = problem(H, N)
    best = None
    its = 0

    def attempt(X):
        nonlocal best, its
        out = _newton(prob, X)
        its += out[3]
        if best is None or out[1] or out[2] < best[2]:
            best = out
        return out[1]

    done = X0 is not None and attempt(X0)
    if quick and not done:  # no restarts (the family's ends)
        X, ok, res, _, J, faces = best
        return _package(sc, st, prob, f, X, ok, res, its, J, faces, anchor)
    if not done:  # one harmonic first (robust), then all of them
        h1 = max(1, 0 if sched is None else sched[1].size)
        p1 = problem(h1, max(64, 4 * h1))
        X1, ok1, *_ = _newton(p1, p1.X_stuck)
        done = ok1 and attempt(_pad(X1, H))
    if not done:  # continuation in the excitation level from the stuck (linear) solution
        Xr = problem(H, N, 0.25).X_stuck
        for frac in (0.25, 0.5, 0.75, 1.0):
            Xr, okr, *_ = _newton(problem(H, N, frac), Xr)
        done = attempt(Xr)
    X, ok, res, _, J, faces = best
    if not ok:
        opened = any((r["status"] == 0).any() for r in faces)
        pol = _polish(prob, X)
        its += pol[3]
        if pol[2] < res:
            X, ok, res, _, J, faces = pol
        # where a face closes the contact dashpot's force c_n pdot jumps: a discontinuity of
        # the residual, whose floor is about c_n pdot (2 / N) times a receptance; accept that
        ok = ok or (opened and res <= OPEN_TOLERANCE)
    if not user_n and N < OPEN_SAMPLES and any((r["status"] == 0).any() for r in faces):
        # a face opens: its normal force has kinks and (through the dashpot) jumps; refine
        return _solve_anchored(sc, st, f, H, OPEN_SAMPLES, True, sched, X, anchor)
    return _package(sc, st, prob, f, X, ok, res, its, J, faces, anchor)


#: slider anchor far beyond any admissible one, m: solving with it gives an end of the interval
_FAR = 1.0


def _solve_one(sc, st, f, H, N, user_n, sched, X0=None, passive=None):
    """The periodic solution the env's history selects (see ``aft`` and the module docstring).

    A face that never slips in the steady state has an interval of admissible sliders
    (a stuck family); its ends are found by two more solves with anchors beyond them, and
    their tip amplitudes give ``tip_amplitude_range``. The member chosen:

    * passive (the env's settled start: from the seated damper, the response grows from
      rest): the admissible slider nearest the seated one, i.e. the seated slider itself
      when admissible, else the end it is pushed to;
    * with a schedule (the per-cycle env switches abruptly from the passive orbit at
      theta = 0): the passive orbit's slider at theta = 0 when admissible (nothing forces
      it to move), else the middle of the interval, where the decaying transient of the
      switch, which slips the face both ways, leaves it on average.

    ``passive``: the passive solution at this frequency, if already solved (it gives the
    schedule's anchor and is the same for every schedule at f).
    """
    anchor0 = None
    if sched is not None:
        p = _solve_anchored(sc, st, f, H, N, user_n, None, None) if passive is None else passive
        anchor0 = p.contact["slider"][:, 0].copy()
    sol = _solve_anchored(sc, st, f, H, N, user_n, sched, X0, anchor0)
    fam = sol.contact["stuck_family"]
    if not fam.any() or not sol.converged:
        return sol
    base = st.z_anchor.copy() if anchor0 is None else anchor0
    chosen = base.copy()
    interval = np.full((2, 2), np.nan)
    tips = [sol.tip_amplitude]
    for face in np.nonzero(fam)[0]:
        ends = []
        for far in (-_FAR, _FAR):
            a = base.copy()
            a[face] = far
            e = _solve_anchored(sc, st, f, H, N, user_n, sched, sol.gap_harmonics, a, quick=True)
            if e.converged:
                ends.append(e.contact["slider"][face, 0])
                tips.append(e.tip_amplitude)
        if len(ends) == 2:
            interval[face] = ends
            tol = 1e-6 * (ends[1] - ends[0]) + 1e-15  # an anchor at an end (a passive touch) is admissible
            if sched is not None and not ends[0] - tol <= base[face] <= ends[1] + tol:
                chosen[face] = 0.5 * (ends[0] + ends[1])
    if np.any(chosen != base):
        new = _solve_anchored(sc, st, f, H, N, user_n, sched, sol.gap_harmonics, chosen)
        if new.converged:
            sol = new
            tips.append(sol.tip_amplitude)
    tips = np.array(tips)
    contact = dict(sol.contact, slider_interval=interval)
    return dataclasses.replace(sol, contact=contact,
                               tip_amplitude_range=np.stack([tips.min(0), tips.max(0)], axis=1))


def _package(sc, st, prob, f, X, ok, res, it, J, faces, anchor=None):
    ls = st.ls
    Q = prob.outputs(X, faces)  # (n, nc)
    fine = _basis(prob.H, max(OUTPUT_SAMPLES, prob.basis.samples)).B.T
    c = ls.root_stress_coefficients
    tips = Q[list(ls.tip_dofs)] @ fine
    q = Q[list(ls.root_dofs)] @ fine
    stress = np.stack([c[0] * q[0] + c[1] * q[1], c[0] * q[2] + c[1] * q[3]])
    half = lambda x: 0.5 * (x.max(axis=1) - x.min(axis=1))  # noqa: E731
    basis = prob.basis
    p_harm = _to_real(prob.p_act)
    p_act = basis.B @ p_harm
    v_r = prob.omega * (basis.D @ Q[ls.radial_dof])
    period = 2.0 * np.pi / prob.omega
    w_act = float(period * np.mean(p_act * v_r)) + prob.ripple_work
    fric = np.array([float(np.sum(r["T"] * r["dz"])) for r in faces])
    sign = int(np.sign(np.linalg.slogdet(J)[0])) if J is not None else 0
    contact = {
        "theta": basis.theta.copy(),
        "normal": np.stack([r["N"] for r in faces]),
        "friction": np.stack([r["T"] for r in faces]),
        "status": np.stack([r["status"] for r in faces]).astype(np.int64),
        "penetration": np.stack([r["p"] for r in faces]),
        "tangential_gap": np.stack([r["s"] for r in faces]),
        "slider": np.stack([r["z"] for r in faces]),
        "radial_load": st.f_c + p_act,
        "stuck_family": np.array([bool(r["stuck_family"]) for r in faces]),
        "slider_interval": np.full((2, 2), np.nan),
        "anchor": (st.z_anchor if anchor is None else np.asarray(anchor, float)).copy(),
    }
    amp = half(tips)
    return PeriodicSolution(
        frequency=float(f),
        damper_mass=float(sc.damper.mass),
        tip_amplitude=amp,
        tip_amplitude_range=np.stack([amp, amp], axis=1),
        root_stress_amplitude=half(stress),
        friction_energy_per_cycle=fric,
        actuator_work_per_cycle=w_act,
        mean_radial_load=float(st.f_c + prob.p_act[0].real),
        converged=ok,
        harmonics=prob.H,
        samples=basis.samples,
        residual=res,
        iterations=it,
        jacobian_sign=sign,
        gap_harmonics=X,
        dof_harmonics=Q,
        actuator_harmonics=p_harm,
        contact=contact,
        tip_dofs=tuple(ls.tip_dofs),
        root_dofs=tuple(ls.root_dofs),
        stress_coefficients=c.copy(),
    )


def steady_state(frequency, *, damper_mass=0.2, excitation_amplitude=None, physics=None, schedule=None,
                 harmonics=None, samples=None) -> PeriodicSolution:
    """Steady periodic response at ``frequency`` Hz by multi-harmonic balance (see the module).

    Args:
        frequency: excitation frequency, Hz (the env's accepted range, (0, 200.5] by default).
        damper_mass: kg, as the env's ``damper_mass``.
        excitation_amplitude: N/m, as the env's (None: the scenario's 120 N/m).
        physics: the env's override dict, e.g. ``{"damper": {"friction_coefficient": 0.5}}``.
        schedule: None for the passive damper on its own centrifugal load, or
            ``{"mean": P0, "cos": [c1, c2, ...], "sin": [s1, s2, ...]}`` (N): the commanded
            total radial load P(theta) = P0 + sum_k c_k cos k theta + s_k sin k theta, theta the
            left blade's excitation phase, clipped to [0, max_load] and played through the
            env's 1 ms zero-order hold (key ``"hold"``, s; 0 for none) and the actuator lag,
            as in ``SemiActiveDamperCycle-v0``.
        harmonics: number of harmonics H (default ``DEFAULT_HARMONICS``).
        samples: AFT samples per period (default ``DEFAULT_SAMPLES``, ``OPEN_SAMPLES`` once a
            face opens); at least 4 H.
    Raises:
        ValueError naming the parameter, the value and what is allowed.
    """
    if np.ndim(frequency) != 0:
        raise ValueError(f"frequency={frequency!r} must be one real number in Hz; use frequency_response "
                         "for several")
    sc, H, N, user_n, sched, freqs = _setup(frequency, damper_mass, excitation_amplitude, physics, schedule,
                                            harmonics, samples)
    return _solve_one(sc, _statics(sc), freqs[0], H, N, user_n, sched)


def frequency_response(frequencies, *, damper_mass=0.2, excitation_amplitude=None, physics=None, schedule=None,
                       harmonics=None, samples=None) -> list[PeriodicSolution]:
    """``steady_state`` at each of ``frequencies`` (Hz), by continuation; in the given order.

    The frequencies are solved in increasing order, each Newton started from the secant
    prediction of the two previous solutions; where it fails, the step is halved (up to
    four times) through intermediate frequencies.
    """
    if isinstance(frequencies, (str, bytes, dict)) or np.ndim(frequencies) != 1 or len(frequencies) == 0:
        raise ValueError(f"frequencies={frequencies!r} must be a non-empty 1-d sequence of frequencies in Hz")
    sc, H, N, user_n, sched, freqs = _setup(list(frequencies), damper_mass, excitation_amplitude, physics,
                                            schedule, harmonics, samples)
    st = _statics(sc)
    order = np.argsort(freqs, kind="stable")
    out = [None] * len(freqs)
    prev = []  # (frequency, gap harmonics) of the last two solutions on the path

    def predict(f):
        if not prev:
            return None
        if len(prev) == 1 or prev[-1][1].shape != prev[-2][1].shape or prev[-1][0] == prev[-2][0]:
            return prev[-1][1]
        (f0, x0), (f1, x1) = prev[-2], prev[-1]
        return x1 + (f - f1) / (f1 - f0) * (x1 - x0)

    def solve(f, depth=0):
        sol = _solve_one(sc, st, f, H, N, user_n, sched, predict(f))
        if not sol.converged and prev and depth < 4:
            solve(0.5 * (prev[-1][0] + f), depth + 1)
            sol = _solve_one(sc, st, f, H, N, user_n, sched, predict(f))
        if sol.converged:
            prev.append((f, sol.gap_harmonics))
            del prev[:-2]
        return sol

    for i in order:
        out[i] = solve(freqs[i])
    return out
