"""Fixed-step core: batched substeps of the exact-discretised model (numba).

Pure functions over a ``DamperModel`` and float64 state arrays of shape
``(n_envs, layout.size)``. No RNG, env or rendering. The hot loops, ``_advance`` (the
substeps) and ``_measure`` (the measurements, columns named in ``fields``), are compiled
with numba; the rest state, contact forces and energy ledger in numpy are in ``state``.
"""

from __future__ import annotations

import functools
import math

import numba
import numpy as np

from .fields import HIST_FIELDS, MEAS, MEAS_FIELDS, MeasColumns  # noqa: F401  (moved to fields; re-exported)
from .model import AUGMENTED_TAIL, DamperModel, Layout

__all__ = ["advance", "measure", "step_and_measure", "StepCall", "play_cycles", "DivergenceError", "mean_rate_for", "HIST_FIELDS", "MEAS_FIELDS",
           "MEAS"]

OPEN, STICK, SLIP_POS, SLIP_NEG = 0, 1, 2, 3
MAX_ITER = 8
#: dissipative actuator: bisections of the admissible command in a constrained piece
DISS_BISECT = 8
#: dissipative actuator: halve constrained pieces (and re-engagements) down to 1/8 substep
DISS_LOCATE = False


class DivergenceError(RuntimeError):
    """The simulated state became non-finite or left the physical range."""


@functools.cache
def _kernel_layout(lay: Layout) -> tuple:
    """The state and augmented indices of ``lay`` in the order the kernels unpack them (the
    kernels take them as an argument, so a kernel from numba's disk cache never holds stale
    offsets): nx, load, then ``StateTail`` (z .. w_act), then ``AugmentedTail`` (command .. rate),
    then the brake's slider, status and augmented slider (``BrakeTail``; -1 without the brake)."""
    nx = lay.nx
    aug = AUGMENTED_TAIL
    return (nx, lay.load, lay.z, lay.time, lay.w_ext, lay.d_mat, lay.d_fric, lay.status, lay.unsettled,
            lay.stored_ref, lay.w_act, nx + aug.command, nx + aug.one, nx + aug.z, nx + aug.load, nx + aug.rate,
            lay.brake_z, lay.brake_status, lay.aug_brake_z)


@numba.njit(cache=True)
def _face_forces(kn, kt, cn, ct, mu, st, p, sf, pd, sd, z):
    """(N, T) of one face in status ``st`` (N)."""
    if st == OPEN:
        return 0.0, 0.0
    nf = kn * p + cn * pd
    if st == STICK:
        return nf, kt * (sf - z) + ct * sd
    sg = 1.0 if st == SLIP_POS else -1.0
    return nf, sg * mu * nf


@numba.njit(cache=True)
def _brake_status(sb, x, v, fb, zb, kb, cb, mub, released):
    """The brake's status at the end of a piece taken in status ``sb``: stuck while the spring
    and dashpot force k_b (x - z_b) + c_b v stays within mu_b F_b; sliding while the slider
    keeps moving the way it slides. A released brake (F_b = 0 over the whole piece) keeps
    sliding: it carries no force, whichever way the wedge moves."""
    if sb == STICK:
        ttr = kb * (x - zb) + cb * v
        if abs(ttr) <= mub * fb:
            return STICK
        return SLIP_POS if ttr > 0.0 else SLIP_NEG
    if released:
        return sb
    sg = 1.0 if sb == SLIP_POS else -1.0
    zend = x - sg * mub * fb / kb
    return sb if sg * (zend - zb) >= 0.0 else STICK


@numba.njit(cache=True)
def _brake_piece(sb, x0, x1, fb1, zb, kb, mub):
    """(slider at the piece's end, the brake's work on the wedge over the piece) for a piece
    taken in brake status ``sb`` from wedge position ``x0`` to ``x1``. Sliding, the slider
    moves so that the spring holds the slip force mu_b F_b; the dissipation is the
    trapezoidal sum of T dz_b, T = k_b (x - z_b) (as a face's), taken >= 0, and the work is
    minus that. (Not fast-math: a released brake's zero stretch must stay exactly zero.)"""
    zb1 = zb
    if sb != STICK:
        sg = 1.0 if sb == SLIP_POS else -1.0
        zb1 = x1 - sg * mub * fb1 / kb
    t_old = kb * (x0 - zb)
    t_new = kb * (x1 - zb1)
    return zb1, -max(0.0, 0.5 * (t_old + t_new) * (zb1 - zb))


@numba.njit(cache=True, fastmath=True)
def _advance(phi, G, rows, quads, kc, cc, mu, h, n, itl, itr, tmean, alpha, n_sub, states, pcmd, exc, msq, hist,
             diss, ivr, lay, brk):
    """Advance every state ``n_sub`` substeps of ``h``. See ``advance``.

    ``diss``: the dissipative actuation (``advance(..., dissipative=True)``), with ``ivr`` the
    state index of the wedge's radial velocity; ``diss=False`` is the force actuator.
    ``lay``: the state and augmented indices, ``_kernel_layout``.
    ``brk``: the brake's (k_b, c_b, mu_b), ``DamperModel.brake_constants`` (empty without it).
    With the brake the achieved "load" is the clamp force F_b, which does not push the wedge;
    the brake's slider and status are advanced like a face's, and the actuator work is the
    brake's friction work on the wedge, -(its dissipation), never positive.
    """
    n_env = states.shape[0]
    n_lev = phi.shape[0] - 1
    units = 1 << n_lev
    nz = phi.shape[3]
    nx, ip, iz, it, iwe, idm, idf, ist, ius, _, iwa, acmd, aone, az, aload, arate, ibz, ibs, abz = lay
    brake = ibz >= 0
    kb = brk[0] if brake else 0.0
    cb = brk[1] if brake else 0.0
    mub = brk[2] if brake else 0.0
    ivd = ivr - n  # the wedge's radial translation
    zb = 0.0
    zeta = np.zeros(nz)
    xnew = np.zeros(nx)
    g = np.zeros(4)
    gv = np.zeros(4)
    gn = np.zeros(4)
    zp = np.zeros(2)
    z1 = np.zeros(2)
    rr = np.zeros(7)
    # face statuses left, right, and the brake's (STICK without it: combination offset 0)
    status = np.full(3, STICK, dtype=np.int64)
    start = np.zeros(3, dtype=np.int64)
    new = np.full(3, STICK, dtype=np.int64)
    record = hist.shape[2] > 0
    for e in range(n_env):
        st = states[e]
        om = exc[e, 0]
        amp = exc[e, 1]
        phl = exc[e, 2]
        phr = exc[e, 3]
        pc = pcmd[e]
        for f in range(2):
            status[f] = int(st[ist + f])
            zp[f] = st[iz + f]
        if brake:
            status[2] = int(st[ibs])
            zb = st[ibz]
        for r in range(4):
            s = 0.0
            for j in range(n):
                s += G[r, j] * st[j]
            gn[r] = s
        acc0 = 0.0
        acc1 = 0.0
        acc2 = 0.0
        acc3 = 0.0
        inv_om2 = 1.0 / (om * om) if om > 0.0 else 0.0
        for k in range(n_sub):
            done = 0
            while done < units:
                lv = 0
                while done % (units >> lv) != 0:
                    lv += 1
                # the achieved load p0e and the command pce the piece runs with (the force
                # actuator: the state's load and the command as given); for the dissipative
                # actuator, the search over pce = s_cur * pc (see ``advance``)
                p0e = st[ip]
                pce = pc
                phase = 0
                s_cur = 1.0
                s_lo = 0.0
                s_hi = 1.0
                n_bis = 0
                while True:
                    hl = h / (1 << lv)
                    t0 = st[it]
                    fl0 = amp * math.cos(om * t0 + phl)
                    fr0 = amp * math.cos(om * t0 + phr)
                    rl = (amp * math.cos(om * (t0 + hl) + phl) - fl0) / hl
                    rrt = (amp * math.cos(om * (t0 + hl) + phr) - fr0) / hl
                    for j in range(nx):
                        zeta[j] = st[j]
                    if diss:
                        vr0 = st[ivr]
                        p0e = st[ip]
                        if phase == 3 or p0e * vr0 > 0.0:
                            p0e = 0.0
                        if phase == 3 or pc * vr0 > 0.0:
                            pce = 0.0
                        else:
                            pce = s_cur * pc
                        zeta[ip] = p0e
                    zeta[acmd] = pce
                    zeta[aone] = 1.0
                    zeta[az] = zp[0]
                    zeta[az + 1] = zp[1]
                    zeta[aload] = fl0
                    zeta[aload + 1] = fr0
                    zeta[arate] = rl
                    zeta[arate + 1] = rrt
                    if brake:
                        zeta[abz] = zb
                    start[0] = status[0]
                    start[1] = status[1]
                    start[2] = status[2]
                    settled = False
                    mode = 0
                    for itn in range(MAX_ITER):
                        mode = 4 * status[0] + status[1] + 16 * (status[2] - STICK)
                        pm = phi[lv, mode]
                        for i in range(nx):
                            s = 0.0
                            for j in range(nz):
                                s += pm[i, j] * zeta[j]
                            xnew[i] = s
                        for r in range(4):
                            s = 0.0
                            sv = 0.0
                            for j in range(n):
                                s += G[r, j] * xnew[j]
                                sv += G[r, j] * xnew[n + j]
                            g[r] = s
                            gv[r] = sv
                        for f in range(2):
                            kn = kc[2 * f]
                            kt = kc[2 * f + 1]
                            p = g[2 * f]
                            sf = g[2 * f + 1]
                            sfo = status[f]
                            if p < 0.0:
                                nw = OPEN
                            elif sfo == OPEN:
                                nw = STICK
                            else:
                                nf = kn * p + cc[2 * f] * gv[2 * f]
                                if sfo == STICK:
                                    ttr = kt * (sf - zp[f]) + cc[2 * f + 1] * gv[2 * f + 1]
                                    if abs(ttr) <= mu * nf:
                                        nw = STICK
                                    elif ttr > 0.0:
                                        nw = SLIP_POS
                                    else:
                                        nw = SLIP_NEG
                                else:
                                    sg = 1.0 if sfo == SLIP_POS else -1.0
                                    zend = sf - sg * mu * nf / kt
                                    nw = sfo if sg * (zend - zp[f]) >= 0.0 else STICK
                            new[f] = nw
                        if brake:
                            new[2] = _brake_status(status[2], xnew[ivd], xnew[ivr], xnew[ip], zb, kb, cb, mub,
                                                   p0e == 0.0 and pce == 0.0)
                        if new[0] == status[0] and new[1] == status[1] and new[2] == status[2]:
                            settled = True
                            break
                        if itn == MAX_ITER - 1:
                            break
                        if itn == MAX_ITER - 2:
                            # a face (or the brake) cycling between stick and slip within
                            # the piece: take it as stuck for this piece
                            for f in range(3):
                                if new[f] != status[f] and new[f] != OPEN and status[f] != OPEN:
                                    new[f] = STICK
                        status[0] = new[0]
                        status[1] = new[1]
                        status[2] = new[2]
                    changed = status[0] != start[0] or status[1] != start[1] or status[2] != start[2]
                    if (changed or not settled) and lv < n_lev:
                        status[0] = start[0]
                        status[1] = start[1]
                        status[2] = start[2]
                        lv += 1
                        phase = 0
                        s_cur = 1.0
                        continue
                    if diss and (p0e != 0.0 or pce != 0.0 or pc != 0.0):
                        v1 = xnew[ivr]
                        rmd = rows[lv, mode]
                        r4 = 0.0
                        r5 = 0.0
                        for j in range(nz):
                            r4 += rmd[4, j] * zeta[j]
                            r5 += rmd[5, j] * zeta[j]
                        w_try = pce * r4 + (p0e - pce) * r5
                        # admissible: no net positive work over the piece and no push along
                        # the velocity at its end
                        ok = w_try <= 0.0 and xnew[ip] * v1 <= 0.0
                        nxt = -1
                        if phase == 0:
                            if ok:
                                if DISS_LOCATE and pce == 0.0 and pc * v1 <= 0.0 and pc * vr0 > 0.0 and lv < n_lev:
                                    nxt = 4  # a released command became admissible: locate it
                            elif pce == 0.0:
                                nxt = 3
                            elif DISS_LOCATE and lv < n_lev:
                                nxt = 4
                            else:
                                nxt = 1
                                s_lo = 0.0
                                s_hi = 1.0
                                n_bis = 0
                        elif phase == 1:
                            if ok:
                                s_lo = s_cur
                            else:
                                s_hi = s_cur
                            if n_bis < DISS_BISECT:
                                nxt = 1
                            elif not (ok and s_cur == s_lo):
                                nxt = 2
                        elif phase == 2 and not ok:
                            nxt = 3
                        if nxt == 4:
                            status[0] = start[0]
                            status[1] = start[1]
                            status[2] = start[2]
                            lv += 1
                            continue
                        if nxt >= 0:
                            status[0] = start[0]
                            status[1] = start[1]
                            status[2] = start[2]
                            phase = nxt
                            if nxt == 1:
                                s_cur = 0.5 * (s_lo + s_hi)
                                n_bis += 1
                            elif nxt == 2:
                                s_cur = s_lo
                            continue
                    break
                if not settled:
                    st[ius] += 1.0
                for f in range(2):
                    sfo = status[f]
                    sf = g[2 * f + 1]
                    if sfo == OPEN:
                        z1[f] = sf
                    elif sfo == STICK:
                        z1[f] = zp[f]
                    else:
                        sg = 1.0 if sfo == SLIP_POS else -1.0
                        nf = kc[2 * f] * g[2 * f] + cc[2 * f] * gv[2 * f]
                        z1[f] = sf - sg * mu * nf / kc[2 * f + 1]
                # exact work and viscous dissipation of this piece
                rm = rows[lv, mode]
                for q in range(7):
                    s = 0.0
                    for j in range(nz):
                        s += rm[q, j] * zeta[j]
                    rr[q] = s
                zb1 = zb
                if brake:
                    zb1, w_act = _brake_piece(status[2], st[ivd], xnew[ivd], xnew[ip], zb, kb, mub)
                else:
                    w_act = pce * rr[4] + (p0e - pce) * rr[5]
                w_ext = fl0 * rr[0] + fr0 * rr[1] + rl * rr[2] + rrt * rr[3] + w_act + rr[6]
                qm = quads[lv, mode]
                dm = 0.0
                for i in range(nz):
                    s = 0.0
                    for j in range(nz):
                        s += qm[i, j] * zeta[j]
                    dm += zeta[i] * s
                st[iwe] += w_ext
                st[iwa] += w_act
                st[idm] += dm
                for f in range(2):
                    kt = kc[2 * f + 1]
                    t_old = kt * (gn[2 * f + 1] - zp[f])
                    t_new = kt * (g[2 * f + 1] - z1[f])
                    st[idf + f] += 0.5 * (t_old + t_new) * (z1[f] - zp[f])
                for i in range(nx):
                    st[i] = xnew[i]
                st[it] = t0 + hl
                for j in range(4):
                    gn[j] = g[j]
                for f in range(2):
                    zp[f] = z1[f]
                    st[iz + f] = z1[f]
                if brake:
                    zb = zb1
                    st[ibz] = zb1
                done += units >> lv
            # tips about their running mean (an exponential moving average with weight
            # alpha per substep; alpha = 0 keeps the reference fixed)
            if alpha > 0.0:
                tmean[e, 0] += alpha * (st[itl] - tmean[e, 0])
                tmean[e, 1] += alpha * (st[itr] - tmean[e, 1])
            tl = st[itl] - tmean[e, 0]
            tr = st[itr] - tmean[e, 1]
            acc0 += tl * tl
            acc1 += tr * tr
            vl = st[n + itl]
            vr = st[n + itr]
            acc2 += tl * tl + vl * vl * inv_om2
            acc3 += tr * tr + vr * vr * inv_om2
            if record:
                hist[e, k, 0] = tl
                hist[e, k, 1] = tr
                for f in range(2):
                    nf, tf = _face_forces(
                        kc[2 * f], kc[2 * f + 1], cc[2 * f], cc[2 * f + 1], mu, status[f],
                        g[2 * f], g[2 * f + 1], gv[2 * f], gv[2 * f + 1], zp[f],
                    )
                    hist[e, k, 2 + 2 * f] = nf
                    hist[e, k, 3 + 2 * f] = tf
                hist[e, k, 6] = g[1] - zp[0]
                hist[e, k, 7] = g[3] - zp[1]
                hist[e, k, 8] = st[ip]
                hist[e, k, 9] = g[1]
                hist[e, k, 10] = g[3]
                hist[e, k, 11] = st[iwa]
                hist[e, k, 12] = st[ivr]
        for f in range(2):
            st[ist + f] = float(status[f])
        if brake:
            st[ibs] = float(status[2])
        msq[e, 0] = acc0 / n_sub
        msq[e, 1] = acc1 / n_sub
        msq[e, 2] = acc2 / n_sub
        msq[e, 3] = acc3 / n_sub


def advance(model: DamperModel, states, actuator_command, excitation, n_sub: int, history: bool = False,
            tip_mean=None, mean_rate: float = 0.0, dissipative: bool = False, tip_ref=None):
    """Advance states in place by ``n_sub`` substeps of ``model.substep`` s.

    ``tip_ref`` (the earlier API: (tip0_L, tip0_R, dtip_L/dP, dtip_R/dP)) is still accepted
    with zero slopes, as a fixed reference (the same as ``tip_mean`` filled with tip0); a
    reference that moves with the actuator load is refused, since it hides the blades'
    load-driven motion.

    Args:
        states: (n_env, layout.size) float64, modified in place.
        actuator_command: (n_env,) commanded actuator load, N (radial, outward positive),
            held over the call; the achieved load follows it with the actuator lag.
        excitation: (n_env, 4) from ``excitation_array``.
        n_sub: number of substeps.
        history: also return the per-substep history (n_env, n_sub, len(HIST_FIELDS)).
        tip_mean: (n_env, 2) float64 reference of the (left, right) tips, m, or None
            (zeros: absolute tips). Updated in place when ``mean_rate`` > 0.
        mean_rate: weight alpha of the running mean per substep, in [0, 1):
            ``mean += alpha (tip - mean)`` after every substep (an exponential moving
            average with time constant ``-substep / log(1 - alpha)``); 0 keeps ``tip_mean``
            fixed.
        dissipative: the strictly dissipative actuator (the env's ``actuation="dissipative"``):
            the achieved load P never does net positive work P v_r on any piece (v_r the
            wedge's radial velocity, outward positive). Each piece of a substep is first
            taken with the command as given (the force actuator); if its load did net
            positive work over the piece, or pushes along v_r at its end, the piece is
            retaken with the command scaled by s in [0, 1), the largest s found by
            ``DISS_BISECT`` bisections for which neither happens (a clipped-optimal law,
            Dyke et al. 1996, that saturates to the admissible set instead of switching
            off). A load of the wrong sign for v_r at the piece's start is released (the
            achieved load set to 0 and the command taken as 0), and a piece that is
            inadmissible even at s = 0 is retaken released. So every piece's actuator work
            is <= 0 and the ledger's ``w_act`` never increases; the positive power left
            is inside pieces whose net is negative. The load follows the command through
            the actuator's lag, so the scheme emulates a brake's holding force only as
            fast as the lag allows: its dynamics depend on the substep until a piece
            is well below the lag (at 0.5 ms the load holds up to about 3 kN over the
            inward half-cycles of the tuned synchronous law; at 0.25 ms and finer it is
            mostly released, and the response converges: tip within 0.3 %, friction within
            1.5 %, ``benchmarks/dissipative_convergence.py``). The env therefore runs this
            mode at a 0.125 ms substep (``damper_env.envs.config.DISSIPATIVE_SUBSTEP``).

    Returns:
        (tip_measures (n_env, 4), history or None): the mean over the substeps of
        x_L^2, x_R^2, and of the squared instantaneous amplitudes
        x_L^2 + (v_L/omega)^2, x_R^2 + (v_R/omega)^2 (m^2), with x = tip - tip_mean. The
        history's tip fields are the same x.
    Raises:
        DivergenceError if a state becomes non-finite or a tip exceeds the blade length.
    """
    if states.dtype != np.float64 or not states.flags.c_contiguous:
        raise TypeError("states must be a C-contiguous float64 array")
    n_env = states.shape[0]
    pc = np.ascontiguousarray(np.broadcast_to(np.asarray(actuator_command, float), (n_env,)))
    exc = np.ascontiguousarray(excitation, dtype=float)
    msq = np.empty((n_env, 4))
    hist = np.empty((n_env, n_sub, len(HIST_FIELDS))) if history else np.empty((n_env, 0, 0))
    if tip_ref is not None:
        ref = np.asarray(tip_ref, float)
        if ref.shape != (4,) or np.any(ref[2:] != 0.0) or tip_mean is not None:
            raise ValueError(f"tip_ref={np.asarray(tip_ref).tolist()!r}: only a fixed reference (tip0_L, tip0_R, 0, 0) is "
                             "accepted, and not together with tip_mean; a reference that moves with the load hides "
                             "the load-driven motion (use tip_mean)")
        tip_mean = np.tile(ref[:2], (n_env, 1))
    tm, alpha = _check_tip_mean(tip_mean, mean_rate, n_env)
    sc = model.scenario
    _advance(
        model.phi,
        model.gap_matrix,
        model.work_rows,
        model.dissipation_forms,
        model.contact_stiffness,
        model.contact_damping,
        sc.damper.friction_coefficient,
        model.substep,
        model.n_dof,
        model.tip_dofs[0],
        model.tip_dofs[1],
        tm,
        alpha,
        int(n_sub),
        states,
        pc,
        exc,
        msq,
        hist,
        bool(dissipative),
        model.n_dof + model.radial_dof,
        _kernel_layout(model.layout),
        model.brake_constants,
    )
    if not msq.max() < sc.beam.length**2:  # also catches NaN
        bad = np.flatnonzero(~np.isfinite(msq).all(1) | (msq > sc.beam.length**2).any(1))
        raise _divergence(model, f" in env(s) {bad.tolist()}")
    return msq, (hist if history else None)


def _check_tip_mean(tip_mean, mean_rate, n_env: int):
    alpha = float(mean_rate)
    if not 0.0 <= alpha < 1.0:
        raise ValueError(f"mean_rate={mean_rate!r} must be in [0, 1)")
    if tip_mean is None:
        if alpha > 0.0:
            raise ValueError("mean_rate > 0 needs a tip_mean array to update")
        return np.zeros((n_env, 2)), 0.0
    if (not isinstance(tip_mean, np.ndarray) or tip_mean.dtype != np.float64 or tip_mean.shape != (n_env, 2)
            or not tip_mean.flags.c_contiguous):
        raise TypeError(f"tip_mean must be a C-contiguous float64 array of shape ({n_env}, 2)")
    return tip_mean, alpha


def mean_rate_for(time_constant: float, substep: float) -> float:
    """Weight per substep of a running mean with ``time_constant`` s (0 for a fixed reference)."""
    return 0.0 if time_constant <= 0.0 or not math.isfinite(time_constant) else -math.expm1(-substep / time_constant)


@numba.njit(cache=True)
def _measure(states, G, kc, cc, mu, M, K, n, itl, itr, wl, wr, f_c, statics, exc, out, oidx, oscale, ooff, obs,
             lay, ivr, brk):
    """Fill ``out`` (columns in the order of ``MEAS_FIELDS``) and ``obs``; see ``measure``. With
    the brake the state's achieved load is the clamp force, which loads the wedge with nothing
    (radial load and statics without it), and the stuck brake spring's energy is stored."""
    _, ip, iz, it, iwe, idm, idf, ist, _, iref, iwa, _, _, _, _, _, ibz, ibs, _ = lay
    for e in range(states.shape[0]):
        st = states[e]
        p = st[ip] if ibz < 0 else 0.0
        out[e, 0] = st[wl] - st[wr] - statics[4] - statics[5] * p
        out[e, 1] = st[n + wl] - st[n + wr]
        out[e, 2] = st[itl] - statics[0] - statics[2] * p
        out[e, 3] = st[itr] - statics[1] - statics[3] * p
        out[e, 4] = f_c + p
        ph = exc[e, 0] * st[it] + exc[e, 2]
        out[e, 5] = math.sin(ph)
        out[e, 6] = math.cos(ph)
        estore = 0.0
        for f in range(2):
            gp = 0.0
            gs = 0.0
            vp = 0.0
            vs = 0.0
            for j in range(n):
                gp += G[2 * f, j] * st[j]
                gs += G[2 * f + 1, j] * st[j]
                vp += G[2 * f, j] * st[n + j]
                vs += G[2 * f + 1, j] * st[n + j]
            stt = int(st[ist + f])
            nf, tf = _face_forces(kc[2 * f], kc[2 * f + 1], cc[2 * f], cc[2 * f + 1], mu, stt, gp, gs, vp, vs, st[iz + f])
            out[e, 7 + f] = nf
            out[e, 9 + f] = tf
            out[e, 11 + f] = stt
            if stt != OPEN:
                estore += 0.5 * kc[2 * f] * gp * gp
            el = gs - st[iz + f]
            estore += 0.5 * kc[2 * f + 1] * el * el
        for i in range(n):
            qi = st[i]
            vi = st[n + i]
            sq = 0.0
            sv = 0.0
            for j in range(n):
                sq += K[i, j] * st[j]
                sv += M[i, j] * st[n + j]
            estore += 0.5 * (qi * sq + vi * sv)
        if ibz >= 0:
            eb = st[ivr - n] - st[ibz]
            estore += 0.5 * brk[0] * eb * eb
        out[e, 13] = st[iwe]
        out[e, 14] = st[idf]
        out[e, 15] = st[idf + 1]
        out[e, 16] = st[idm]
        out[e, 17] = estore - st[iref]
        out[e, 18] = st[it]
        out[e, 19] = st[itl]
        out[e, 20] = st[itr]
        out[e, 21] = exc[e, 0] / (2.0 * math.pi)
        out[e, 22] = st[iwa]
        if ibz >= 0:  # the brake: its force on the wedge's radial translation, status, clamp
            sb = int(st[ibs])
            if sb == STICK:
                out[e, 23] = brk[0] * (st[ivr - n] - st[ibz]) + brk[1] * st[ivr]
            else:
                out[e, 23] = (1.0 if sb == SLIP_POS else -1.0) * brk[2] * st[ip]
            out[e, 24] = sb
            out[e, 25] = st[ip]
        else:
            out[e, 23] = 0.0
            out[e, 24] = 0.0
            out[e, 25] = 0.0
        for k in range(oidx.shape[0]):
            obs[e, k] = out[e, oidx[k]] * oscale[k] + ooff[k]


@numba.njit(cache=True)
def _advance_measure(phi, G, rows, quads, kc, cc, mu, h, n, itl, itr, tmean, alpha, n_sub, states, pcmd, exc,
                     msq, M, K, wl, wr, f_c, statics, out, oidx, oscale, ooff, obs, diss, ivr, lay, brk):
    _advance(phi, G, rows, quads, kc, cc, mu, h, n, itl, itr, tmean, alpha, n_sub, states, pcmd, exc, msq,
             np.empty((0, 0, 0)), diss, ivr, lay, brk)
    _measure(states, G, kc, cc, mu, M, K, n, itl, itr, wl, wr, f_c, statics, exc, out, oidx, oscale, ooff, obs,
             lay, ivr, brk)
    worst = 0.0
    for e in range(msq.shape[0]):
        for j in range(4):
            v = msq[e, j]
            if not v < 1e300:
                return math.inf
            worst = max(worst, v)
    return worst


def step_and_measure(model: DamperModel, states, command, exc, n_sub: int, msq, tip_mean, mean_rate, statics,
                     meas, obs_map, obs, dissipative: bool = False):
    """``advance`` then ``measure`` in one compiled call, without argument conversion (the
    env's hot path). ``command`` (n_env,), ``exc`` (n_env, 4) and ``tip_mean`` (n_env, 2, see
    ``advance``) must be contiguous float64; the tip measures go into ``msq`` (n_env, 4);
    ``dissipative`` as in ``advance``. Raises ``DivergenceError``."""
    StepCall(model, states, command, exc, n_sub, msq, tip_mean, mean_rate, statics, meas, obs_map, obs,
             dissipative)()


class StepCall:
    """``step_and_measure`` with its arguments bound once: calling it advances and measures the
    arrays it was built with, in place, as ``step_and_measure`` would (the same compiled call),
    without rebuilding the argument list each time. For a caller that steps the same arrays
    many times (``DamperSim``): the arrays must stay the same objects, written in place."""

    __slots__ = ("model", "args", "limit")

    def __init__(self, model: DamperModel, states, command, exc, n_sub: int, msq, tip_mean, mean_rate, statics,
                 meas, obs_map, obs, dissipative: bool = False):
        self.model = model
        self.args = _step_args(model, states, command, exc, n_sub, msq, tip_mean, mean_rate, statics, meas, obs_map,
                               obs, dissipative)
        self.limit = model.scenario.beam.length**2

    def __call__(self) -> None:
        """One step; raises ``DivergenceError``."""
        if not _advance_measure(*self.args) < self.limit:
            raise _divergence(self.model, "")


def _step_args(model: DamperModel, states, command, exc, n_sub, msq, tip_mean, mean_rate, statics, meas, obs_map,
               obs, dissipative) -> tuple:
    """The arguments of ``_advance_measure`` (and the head of ``_play_cycle``'s) for ``model``."""
    wl, _, wr, _ = model.platform_dofs
    return (model.phi, model.gap_matrix, model.work_rows, model.dissipation_forms,
            model.contact_stiffness, model.contact_damping, model.scenario.damper.friction_coefficient,
            model.substep, model.n_dof, model.tip_dofs[0], model.tip_dofs[1], tip_mean, float(mean_rate), n_sub,
            states, command, exc, msq, model.mass, model.stiffness, wl, wr,
            float(model.const_force[model.radial_dof]), statics, meas, *obs_map, obs,
            bool(dissipative), model.n_dof + model.radial_dof, _kernel_layout(model.layout), model.brake_constants)


@numba.njit(cache=True)
def _play_cycle(phi, G, rows, quads, kc, cc, mu, h, n, itl, itr, tmean, alpha, n_sub, states, pcmd, exc,
                msq, M, K, wl, wr, f_c, statics, out, oidx, oscale, ooff, obs, diss, ivr, lay, brk,
                semi_active, f_cmd, p0, cs, ss, max_load, clip_load, i_sin, i_cos, i_load, root_cols, limit,
                out_meas, out_roots, out_obs_load, out_cmds):
    """``n`` control periods of one env under the schedule P(theta) = p0 + sum_k cs[k] cos (k+1)
    theta + ss[k] sin (k+1) theta (N), sampled at each period's start from the measured phase,
    clipped to [0, clip_load] (``clip_load`` <= max_load: the actuator's range, or a controller's
    own lower ceiling) and commanded as the env's action is (``envs.cycle.play_schedule_reference``
    computes the same, operation for operation, through ``DamperSim.step``). Returns the step index at which a
    tip measure passed ``limit`` (divergence), or -1."""
    nh = cs.shape[0]
    for i in range(out_cmds.shape[0]):
        s1 = out[0, i_sin]
        c1 = out[0, i_cos]
        load = p0 + cs[0] * c1 + ss[0] * s1
        ck = c1
        sk = s1
        for k in range(1, nh):
            ck, sk = ck * c1 - sk * s1, sk * c1 + ck * s1
            load += cs[k] * ck + ss[k] * sk
        load = min(max(load, 0.0), clip_load)
        out_cmds[i] = load
        if semi_active:
            a = 2.0 * load / max_load - 1.0
            pcmd[0] = 0.5 * (a + 1.0) * max_load - f_cmd
        else:
            pcmd[0] = 0.0
        worst = _advance_measure(phi, G, rows, quads, kc, cc, mu, h, n, itl, itr, tmean, alpha, n_sub, states, pcmd,
                                 exc, msq, M, K, wl, wr, f_c, statics, out, oidx, oscale, ooff, obs, diss, ivr, lay,
                                 brk)
        if not worst < limit:
            return i
        for j in range(out.shape[1]):
            out_meas[i, j] = out[0, j]
        out_obs_load[i] = obs[0, i_load]
        for j in range(root_cols.shape[0]):
            out_roots[i, j] = states[0, root_cols[j]]
    return -1


@numba.njit(cache=True)
def _play_cycles(phi, G, rows, quads, kc, cc, mu, h, n, itl, itr, tmean, alpha, n_sub, states, pcmd, exc,
                 msq, M, K, wl, wr, f_c, statics, out, oidx, oscale, ooff, obs, diss, ivr, lay, brk,
                 semi_active, f_cmd, p0, cs, ss, max_load, clip_load, i_sin, i_cos, i_load, root_cols, limit,
                 env_rows, n_steps, out_meas, out_roots, out_obs_load, out_cmds):
    """``_play_cycle`` for each env ``env_rows[r]`` of the batch (one model), through its own
    ``n_steps[r]`` control periods under its own schedule (``p0[e]``, ``cs[e]``, ``ss[e]``,
    counted from ``f_cmd[e]``, clipped at ``clip_load[e]``); the outputs are padded, (n_env, max steps, ...). Envs are
    independent, so each runs its whole cycle before the next: the same operations, in the
    same order, as one ``_play_cycle`` per env. Returns the first env that diverged, or -1."""
    for r in range(env_rows.shape[0]):
        e = env_rows[r]
        m = n_steps[r]
        bad = _play_cycle(phi, G, rows, quads, kc, cc, mu, h, n, itl, itr, tmean[e : e + 1], alpha, n_sub,
                          states[e : e + 1], pcmd[e : e + 1], exc[e : e + 1], msq[e : e + 1], M, K, wl, wr, f_c,
                          statics, out[e : e + 1], oidx, oscale, ooff, obs[e : e + 1], diss, ivr, lay, brk,
                          semi_active, f_cmd[e], p0[e], cs[e], ss[e], max_load, clip_load[e], i_sin, i_cos, i_load,
                          root_cols,
                          limit, out_meas[e, :m], out_roots[e, :m], out_obs_load[e, :m], out_cmds[e, :m])
        if bad >= 0:
            return e
    return -1


def play_cycles(model: DamperModel, states, command, exc, n_sub: int, msq, tip_mean, mean_rate, statics, meas,
                obs_map, obs, dissipative: bool, semi_active: bool, f_c, p0, cs, ss, max_load: float, i_load: int,
                root_cols, env_rows, n_steps, out_meas, out_roots, out_obs_load, out_cmds, clip_load=None) -> None:
    """``_play_cycle`` for the envs ``env_rows`` of a batch that share ``model``, each through its
    own ``n_steps`` control periods under its own schedule, in one compiled call. Per-env
    arguments are arrays over the whole batch: ``f_c`` (n_env,), ``p0`` (n_env,), ``cs`` and
    ``ss`` (n_env, harmonics); the outputs are padded to (n_env, max(n_steps), ...), each env's
    rows ``[:n_steps]`` filled. ``command`` (n_env,) is left at each env's last command.
    ``clip_load`` (n_env,): each env's ceiling of the commanded load, at most ``max_load``
    (None: ``max_load`` for every env). Raises ``DivergenceError``."""
    n_env = states.shape[0]
    if clip_load is None:
        clip_load = np.full(n_env, float(max_load))
    else:
        clip_load = np.ascontiguousarray(clip_load, float)
        if clip_load.shape != (n_env,) or not np.all((clip_load >= 0.0) & (clip_load <= max_load)):
            raise ValueError(f"clip_load must be {n_env} loads in [0, max_load={max_load}] N; got {clip_load!r:.120}")
    bad = _play_cycles(
        *_step_args(model, states, command, exc, n_sub, msq, tip_mean, mean_rate, statics, meas, obs_map, obs,
                    dissipative),
        bool(semi_active), np.ascontiguousarray(f_c, float), np.ascontiguousarray(p0, float),
        np.ascontiguousarray(cs, float), np.ascontiguousarray(ss, float),
        float(max_load), clip_load, int(MEAS.phase_sin), int(MEAS.phase_cos), int(i_load),
        np.ascontiguousarray(root_cols, np.int64), float(model.scenario.beam.length**2),
        np.ascontiguousarray(env_rows, np.int64), np.ascontiguousarray(n_steps, np.int64),
        out_meas, out_roots, out_obs_load, out_cmds,
    )
    if bad >= 0:
        raise _divergence(model, f" in env {bad}")


def _divergence(model: DamperModel, where: str) -> DivergenceError:
    return DivergenceError(
        f"simulation diverged{where}: a blade tip moved more than the blade length "
        f"({model.scenario.beam.length} m) or became non-finite, at excitation amplitude "
        f"{model.scenario.excitation.amplitude} N/m. The steps are exact matrix exponentials, so a "
        "shorter control_period does not help: the response itself is that large, and a linear beam "
        "model means nothing at tip amplitudes of that size. Lower excitation_amplitude (the tip "
        "amplitude grows in proportion to it), or check physics overrides that remove the damping "
        "(e.g. material_loss=0 with the damper released)"
    )


_NO_IDX = np.zeros(0, dtype=np.int64)
_NO_F = np.zeros(0)
_NO_OBS = np.zeros((0, 0), dtype=np.float32)


def measure(model: DamperModel, states, statics, excitation, out=None, obs_map=None, obs=None) -> np.ndarray:
    """Rig signals, contact forces and the energy ledger of each state, (n_env, len(MEAS_FIELDS)).

    ``statics`` = (tip0_L, tip0_R, dtip_L/dP, dtip_R/dP, rel0, drel/dP): static tip and
    platform positions under the base load and their change per newton of actuator load.
    ``obs_map`` = (indices, scales, offsets) fills ``obs`` (float32) with
    ``out[:, indices] * scales + offsets``.
    """
    if out is None:
        out = np.empty((states.shape[0], len(MEAS_FIELDS)))
    wl, _, wr, _ = model.platform_dofs
    _measure(
        states, model.gap_matrix, model.contact_stiffness, model.contact_damping,
        model.scenario.damper.friction_coefficient, model.mass, model.stiffness, model.n_dof,
        model.tip_dofs[0], model.tip_dofs[1], wl, wr, float(model.const_force[model.radial_dof]),
        np.asarray(statics, float), excitation, out,
        *(obs_map if obs_map is not None else (_NO_IDX, _NO_F, _NO_F)),
        obs if obs is not None else _NO_OBS,
        _kernel_layout(model.layout),
        model.n_dof + model.radial_dof,
        model.brake_constants,
    )
    return out


_MOVED_TO_STATE = ("excitation_array", "initial_state", "tip_displacement", "contact_forces", "energy_ledger",
                   "stored_energy", "_stored_energy")


def __getattr__(name: str):
    # moved to state; re-exported for existing imports (lazily: state imports this module)
    if name in _MOVED_TO_STATE:
        from . import state

        return getattr(state, name.lstrip("_"))
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
