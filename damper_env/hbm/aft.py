"""The contact law of the two wedge faces in alternating frequency-time (AFT) form.

Harmonic basis. A periodic signal is held by its real coefficients
``c = (a_0, a_1, b_1, ..., a_H, b_H)``: x(theta) = a_0 + sum_k a_k cos k theta + b_k sin k theta,
with theta = omega t over one period sampled at theta_i = 2 pi i / N, i = 0..N-1
(``Basis``). ``B`` (N, 2H+1) evaluates, ``D`` evaluates d/dtheta, ``E`` (2H+1, N)
projects back (E B = I for N > 2H).

The face law (the time-domain law of ``damper_env.physics.core``, written per sample).
With the penetration p, the tangential gap s and their rates from the harmonics:

* normal force N = k_n p + c_n pdot on a closed face (p >= 0), 0 on an open one (p < 0);
* tangential: a Jenkins element, spring k_t in series with a Coulomb slider z, plus the
  tangential dashpot c_t in parallel with the spring while stuck. Writing
  y = s + (c_t / k_t) sdot, the stuck force k_t (s - z) + c_t sdot is k_t (y - z), and the
  slider obeys the play (backlash) operator of half-width w = mu max(N, 0) / k_t on y:

      z_i = clamp(z_{i-1}, y_i - w_i, y_i + w_i),      T_i = k_t (y_i - z_i).

  Stick is z_i = z_{i-1}; slip+ (T = +mu N) is z_i = y_i - w_i, slip- the other bound.
  This is the time-domain stick test |k_t (s - z) + c_t sdot| <= mu N and the slip force
  +-mu N exactly; in slip the env keeps its slider at s -+ w rather than y -+ w, so its
  force jumps by c_t sdot when the face sticks again while ours stays continuous (c_t sdot is
  about 5 N against mu N of about 1.7 kN in the default scenario).
  An open face has w = 0, so z follows y and the face closes again relaxed (T = 0), as in
  the env (its slider follows s while open). A normal load that varies over the cycle enters
  through w_i: the bounds move with it, and a stuck face whose N falls slips.

The history-dependent mean. The composition of the N clamps over a period is itself a
clamp, clamp(z, L, U) (found by a prefix scan in log2 N vectorised steps). If L = U some
sample slips in each direction and the periodic slider is unique. If L < U every z in
[L, U] is a periodic solution in which the face never slips: the stuck family, whose
mean tangential force depends on history. Here z* = clamp(z_anchor, L, U): the admissible
slider nearest an anchor. ``solver._solve_one`` chooses the anchor to follow the env's
history: for the passive damper the slider of the env's seated state
(``core.initial_state``: the wedge's frictionless static equilibrium, tangential springs
relaxed), which the settled warm-up starts from and keeps as long as the face never slips
(the response grows from rest, so the face is pushed only to the nearest end of the
interval); for a schedule, see there. Since [L, U] moves with z*, the admissible set of
the whole solution is found by solving with anchors beyond both ends.

Jacobian (analytic). Every sample's slider is set by its *anchor* a(i), the last sample at
or before i (cyclically) that slipped or was open: z_i = y_a - sg_a w_a. So
T_i = k_t (y_i - y_a) + sg_a mu N_a, and d(N, T)_i depends on the harmonics only through
the samples i and a(i) (B[a] and D[a] by fancy indexing). A face that never slips has
z = z_anchor, a constant.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["Basis", "FaceLaw", "play_periodic", "face_forces"]

OPEN, STICK, SLIP_POS, SLIP_NEG = 0, 1, 2, 3


@dataclass(frozen=True, eq=False)
class Basis:
    """Real Fourier basis of ``harmonics`` H on ``samples`` N points over one period."""

    harmonics: int
    samples: int
    theta: np.ndarray  # (N,)
    B: np.ndarray  # (N, 2H+1)
    D: np.ndarray  # (N, 2H+1) d/dtheta
    E: np.ndarray  # (2H+1, N)
    orders: np.ndarray  # (2H+1,) harmonic order of each coefficient

    @classmethod
    def build(cls, harmonics: int, samples: int) -> Basis:
        H, N = harmonics, samples
        th = 2.0 * math.pi * np.arange(N) / N
        k = np.arange(1, H + 1)
        c = np.cos(np.outer(th, k))
        s = np.sin(np.outer(th, k))
        B = np.empty((N, 2 * H + 1))
        D = np.zeros((N, 2 * H + 1))
        B[:, 0] = 1.0
        B[:, 1::2] = c
        B[:, 2::2] = s
        D[:, 1::2] = -s * k
        D[:, 2::2] = c * k
        E = B.T * (2.0 / N)
        E[0] *= 0.5
        orders = np.zeros(2 * H + 1, dtype=np.int64)
        orders[1::2] = k
        orders[2::2] = k
        return cls(H, N, th, B, D, E, orders)

    def evaluate(self, coef: np.ndarray, theta: np.ndarray) -> np.ndarray:
        """Signals of coefficient rows ``coef`` (..., 2H+1) at the angles ``theta``."""
        k = np.arange(1, self.harmonics + 1)
        c = np.cos(np.outer(theta, k))
        s = np.sin(np.outer(theta, k))
        return coef[..., :1] + coef[..., 1::2] @ c.T + coef[..., 2::2] @ s.T


def play_periodic(y: np.ndarray, w: np.ndarray, z_anchor: float, shift=None):
    """Periodic play operator: (z (N,), slipped (N,) bool, sign (N,) +-1, stuck_family bool).

    z_i = clamp(z_{i-1}, y_i - w_i, y_i + w_i) with z_{-1} = z_{N-1}; among the periodic
    solutions the one nearest ``z_anchor`` (see the module docstring). ``slipped[i]``: z_i
    was set by a bound (or the face had no width, w_i = 0); ``sign[i]`` is +1 at the lower
    bound (slip+, T = +k_t w), -1 at the upper one. ``shift`` = (d_lo, d_hi) narrows the
    band to [y - w + d_lo, y + w - d_hi] (the hold's dither, ``solver._hold_ripple``); where
    that inverts it, both bounds are its centre.
    """
    lo = y - w
    hi = y + w
    if shift is not None:
        lo = lo + shift[0]
        hi = hi - shift[1]
        bad = lo > hi
        if bad.any():
            mid = 0.5 * (lo + hi)
            lo = np.where(bad, mid, lo)
            hi = np.where(bad, mid, hi)
    L = lo.copy()
    U = hi.copy()
    n = y.size
    d = 1
    while d < n:  # prefix composition of clamps (Hillis-Steele scan)
        L[d:], U[d:] = np.clip(L[:-d], L[d:], U[d:]), np.clip(U[:-d], L[d:], U[d:])
        d *= 2
    z_end = min(max(z_anchor, L[-1]), U[-1])
    z = np.clip(z_end, L, U)
    zp = np.empty_like(z)
    zp[0] = z_end
    zp[1:] = z[:-1]
    # at or beyond a bound: the bound sets z_i (equality is the touch of a stuck family at
    # the end of [L, U] nearest the anchor; clip returns its bound bit for bit)
    below = zp <= lo
    above = (zp >= hi) & ~below
    slipped = below | above | (w <= 0.0)
    sign = np.where(above, -1.0, 1.0)
    return z, slipped, sign, bool(L[-1] < U[-1])


@dataclass(frozen=True)
class FaceLaw:
    """Constants of one face: stiffnesses (N/m), dashpots (N s/m), friction coefficient."""

    kn: float
    kt: float
    cn: float
    ct: float
    mu: float


def face_forces(law: FaceLaw, basis: Basis, omega: float, P: np.ndarray, S: np.ndarray, z_anchor: float,
                jacobian: bool = True, dither=None):
    """Forces of one face over the period from its gap harmonics ``P`` (p) and ``S`` (s).

    Returns a dict with the time samples (``p``, ``s``, ``pd``, ``sd``, ``N``, ``T``,
    ``z``, ``status``, ``dz``), the harmonics of the *nonlinear remainder*
    ``fN = N - k_n p - c_n pdot`` and ``fT = T - k_t s - c_t sdot`` (the part not in the
    stuck, closed springs and dashpots of the condensed linear system) and, with
    ``jacobian``, their derivatives ``dfN_dP``, ``dfT_dP``, ``dfT_dS`` (each (2H+1, 2H+1);
    dfN/dS = 0).
    """
    B, D, E = basis.B, basis.D, basis.E
    p = B @ P
    pd = omega * (D @ P)
    s = B @ S
    sd = omega * (D @ S)
    closed = p >= 0.0
    n_lin = law.kn * p + law.cn * pd
    N = np.where(closed, n_lin, 0.0)
    w = law.mu * np.maximum(N, 0.0) / law.kt
    y = s + (law.ct / law.kt) * sd
    z, slipped, sign, family = play_periodic(y, w, z_anchor, dither)
    live = N > 0.0 if dither is None else (N > 0.0) & (2.0 * w > dither[0] + dither[1])
    T = law.kt * (y - z)
    fN_t = np.where(closed, 0.0, -n_lin)
    fT_t = -law.kt * z
    status = np.where(~closed, OPEN, np.where(slipped, np.where(sign > 0, SLIP_POS, SLIP_NEG), STICK))
    zprev = np.roll(z, 1)
    out = {
        "p": p, "s": s, "pd": pd, "sd": sd, "N": N, "T": T, "z": z, "status": status,
        "dz": z - zprev, "stuck_family": family,
        "fN": E @ fN_t, "fT": E @ fT_t,
    }
    if not jacobian:
        return out
    idx = np.where(slipped, np.arange(p.size), -1)
    anchor = np.maximum.accumulate(idx)
    has_slip = idx.max() >= 0
    if has_slip:
        anchor = np.where(anchor < 0, idx.max(), anchor)  # before the first slip: the period's last
    Nb = law.kn * B + (law.cn * omega) * D  # dN/dP of a closed sample
    # dfN/dP = -(k_n B + c_n w D) on open samples
    dfN_dP = -(E * (~closed)) @ Nb
    if has_slip:
        Y = B + (law.ct * omega / law.kt) * D
        a = anchor
        # z_i = y_a - sg_a w_a  ->  dfT = -k_t dz = -k_t dy_a + sg_a mu dN_a
        dfT_dS = -law.kt * (E @ Y[a])
        gain = sign[a] * law.mu * live[a]
        dfT_dP = (E * gain) @ Nb[a]
    else:
        dfT_dS = np.zeros((B.shape[1], B.shape[1]))
        dfT_dP = np.zeros_like(dfT_dS)
    out.update(dfN_dP=dfN_dP, dfT_dP=dfT_dP, dfT_dS=dfT_dS)
    return out
