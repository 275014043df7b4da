"""The per-cycle env's inner loop and cycle bookkeeping: where each cycle starts and ends, the
1 ms samples of a cycle played under a load schedule, and the cycle's harmonic features."""

from __future__ import annotations

import numba
import numpy as np

from ..physics import core
from ..physics.fields import MEAS
from ..physics.stress import _stress_pair
from .actions import action_for_load, load_for_action
from .config import OBS_BOUND, PLATFORM_REF, TIP_REF
from .sim import OBS_LOAD, DamperSim

__all__ = ["cycle_weights", "play_schedule_reference", "sample_rows", "check_samples", "harmonic_features",
           "FEATURE_BOUND", "N_FEATURES", "SAMPLE_FIELDS",
           "COL_TIME", "COL_TIPS", "COL_STRESS"]

#: bound of the tip and platform harmonic features: |a_h| <= 2 max|x - mean| <= 4 max|x|,
#: with |x| / TIP_REF and |w_L - w_R| / PLATFORM_REF at most OBS_BOUND (else DivergenceError)
FEATURE_BOUND = 4.0 * OBS_BOUND
#: harmonic features of one cycle: 1x and 2x cos/sin of both tips (8), 1x cos/sin of the platform gap (2)
N_FEATURES = 10
#: columns of a cycle's sample rows (``sample_rows``): time (s), absolute tips (m), platform
#: relative displacement / PLATFORM_REF, excitation phase sin and cos, root stresses (Pa)
SAMPLE_FIELDS = ("time", "tip_left", "tip_right", "relative_displacement", "phase_sin", "phase_cos",
                 "stress_left", "stress_right")
#: the sample rows' time column and the slices of its tips and root stresses
COL_TIME, COL_TIPS, COL_STRESS = 0, slice(1, 3), slice(6, 8)


def cycle_weights(times: np.ndarray, t_a: float, t_b: float) -> np.ndarray:
    """Quadrature weights of samples at ``times`` for the integral over [t_a, t_b].

    The integrand is interpolated linearly between samples (trapezoidal rule, the end
    intervals cut at t_a and t_b), so ``w @ g`` integrates the piecewise-linear ``g``
    exactly; the weights are non-negative and sum to t_b - t_a. ``times`` must be
    increasing and cover [t_a, t_b] (t_a and t_b are clipped to the first and last time).
    """
    s = np.asarray(times, float)
    t_a = min(max(t_a, s[0]), s[-1])
    t_b = min(max(t_b, t_a), s[-1])
    s0, s1 = s[:-1], s[1:]
    u = np.clip(t_a, s0, s1)
    v = np.clip(t_b, s0, s1)
    length = v - u
    dt = s1 - s0
    au = (u - s0) / dt
    av = (v - s0) / dt
    w = np.zeros(s.size)
    w[:-1] += length * (2.0 - au - av) * 0.5
    w[1:] += length * (au + av) * 0.5
    return w


def _schedule_buffers(a, n: int, root_cols, gain: float, max_load: float):
    """The schedule's coefficients (P0, c_k, s_k in N, times ``gain``) and the output arrays of
    ``n`` steps."""
    p0 = load_for_action(a[0], max_load) * gain
    cs = 0.5 * max_load * a[1::2] * gain
    ss = 0.5 * max_load * a[2::2] * gain
    return p0, cs, ss, np.empty((n, len(MEAS))), np.empty((n, len(root_cols))), np.empty(n), np.empty(n)


def play_schedule_reference(sim: DamperSim, a: np.ndarray, n: int, root_cols: list[int], gain: float = 1.0):
    """Play the action's load schedule through env 0 of ``sim`` for ``n`` 1 ms steps, one step at
    a time through ``DamperSim.step``: the slow reference of ``core.play_cycles`` (what
    ``CycleBatch.play`` runs; ``tests/envs/test_per_cycle.py``).

    Each step commands P(theta) = g (P0 + sum_k (c_k cos k theta + s_k sin k theta)), clipped to
    [0, max_load], at the phase of the step's start, with g = ``gain`` (1: the action's loads
    as they are; ``level_normalized``: the response level). Returns the measurement rows (n,
    len(MEAS)), the root columns ``root_cols`` of the state (n, 4), obs 4 (n,) and the
    commanded total loads (n,), each at the end of each step.
    """
    max_load = sim.max_load
    h = (a.size - 1) // 2
    p0, cs, ss, meas, roots, obs_load, cmds = _schedule_buffers(a, n, root_cols, gain, max_load)
    m = sim.meas[0]  # a view: the sim measures in place
    act = np.zeros(1)
    for i in range(n):
        s1, c1 = m[MEAS.phase_sin], m[MEAS.phase_cos]
        load = p0 + cs[0] * c1 + ss[0] * s1
        if h > 1:
            ck, sk = c1, s1
            for k in range(1, h):
                ck, sk = ck * c1 - sk * s1, sk * c1 + ck * s1
                load += cs[k] * ck + ss[k] * sk
        load = min(max(load, 0.0), max_load)
        cmds[i] = load
        act[0] = action_for_load(load, max_load)
        sim.step(act)
        meas[i] = m
        obs_load[i] = sim.obs[0, OBS_LOAD]
        roots[i] = sim.states[0, root_cols]
    return meas, roots, obs_load, cmds


def sample_rows(meas: np.ndarray, roots: np.ndarray, coef: np.ndarray) -> np.ndarray:
    """The cycle's sample rows (``SAMPLE_FIELDS``) from measurement rows and the states' root
    columns (w1_L, psi1_L, w1_R, psi1_R) with the root stress coefficients ``coef``."""
    rows = np.empty((meas.shape[0], len(SAMPLE_FIELDS)))
    rows[:, 0] = meas[:, MEAS.time]
    rows[:, 1:3] = meas[:, MEAS.tips]
    rows[:, 3] = meas[:, MEAS.relative_displacement] / PLATFORM_REF
    rows[:, 4] = meas[:, MEAS.phase_sin]
    rows[:, 5] = meas[:, MEAS.phase_cos]
    rows[:, 6:8] = _stress_pair(roots[:, 0], roots[:, 1], roots[:, 2], roots[:, 3], coef)
    return rows


def check_samples(rows: np.ndarray) -> None:
    """Divergence guard that keeps the features within their declared bounds."""
    if not (np.abs(rows[:, 1:3]).max() / TIP_REF <= OBS_BOUND and np.abs(rows[:, 3]).max() <= OBS_BOUND):
        raise core.DivergenceError(
            "a tip or platform sample is non-finite or beyond the physical range: the simulation diverged"
        )


def harmonic_features(rows: np.ndarray, t_a: float, t_b: float, out: np.ndarray):
    """The cycle [t_a, t_b]'s harmonic features of the sample ``rows`` into ``out[:N_FEATURES]``.

    For a signal x with cycle mean m, ``a_h = 2/T int (x - m) cos(h theta) dt`` and
    ``b_h = 2/T int (x - m) sin(h theta) dt`` (``cycle_weights``): tips L, R at 1x, then at
    2x, in TIP_REF, then the platform gap at 1x. Returns (ms, mss): the mean squares about
    the cycle mean of the two tips (m^2) and of the two root stresses (Pa^2).
    """
    w = cycle_weights(rows[:, 0], t_a, t_b)
    span = float(w.sum())
    x = rows[:, 1:4]
    mean = w @ x / span
    dx = x - mean
    ms = w @ (dx[:, :2] ** 2) / span
    sg = rows[:, 6:8]
    mss = w @ ((sg - w @ sg / span) ** 2) / span
    s1, c1 = rows[:, 4], rows[:, 5]
    c2, s2 = c1 * c1 - s1 * s1, 2.0 * s1 * c1
    wd = (2.0 / span) * w[:, None] * dx
    f = out
    tips = wd[:, :2] / TIP_REF
    f[0:2] = tips[:, 0] @ c1, tips[:, 0] @ s1
    f[2:4] = tips[:, 1] @ c1, tips[:, 1] @ s1
    f[4:6] = tips[:, 0] @ c2, tips[:, 0] @ s2
    f[6:8] = tips[:, 1] @ c2, tips[:, 1] @ s2
    f[8:10] = wd[:, 2] @ c1, wd[:, 2] @ s1
    return ms, mss


# ------------------------------------------------------------------ the compiled path


@numba.njit(cache=True)
def _cycle_features(meas, roots, n_steps, env_rows, cols, coef, t_a, t_b, carry, n_carry, rows, feats, ms, mss,
                    load_mean, obs_load, tip_ref, platform_ref, bound):
    """``sample_rows``, ``check_samples`` and ``harmonic_features`` of each env ``env_rows[r]``'s
    cycle, compiled: the same formulas, summed in sample order (so equal to the numpy path
    at rounding level, not bit for bit). ``meas`` (n_env, cap, n_meas), ``roots`` (n_env,
    cap, 4) and ``obs_load`` (n_env, cap) hold the cycle's ``n_steps[r]`` steps; ``carry``
    (n_env, 2, 8) the last two sample rows of the cycle before, replaced by this cycle's;
    ``rows`` (n_env, cap + 2, 8) receives the carried and the new sample rows. ``cols``:
    the measurement columns of time, tip L, tip R, relative displacement, phase sin, cos.
    Fills ``feats`` (n_env, 10), ``ms``, ``mss`` (n_env, 2) and ``load_mean`` (n_env,).
    Returns the first env whose samples break the divergence guard, or -1."""
    for r in range(env_rows.shape[0]):
        e = env_rows[r]
        m = n_steps[r]
        nc = n_carry[e]
        for i in range(nc):
            for j in range(8):
                rows[e, i, j] = carry[e, 2 - nc + i, j]
        ok = True
        lsum = 0.0
        for i in range(m):
            q = rows[e, i + nc]
            q[0] = meas[e, i, cols[0]]
            q[1] = meas[e, i, cols[1]]
            q[2] = meas[e, i, cols[2]]
            q[3] = meas[e, i, cols[3]] / platform_ref
            q[4] = meas[e, i, cols[4]]
            q[5] = meas[e, i, cols[5]]
            q[6] = roots[e, i, 0] * coef[0] + roots[e, i, 1] * coef[1]
            q[7] = roots[e, i, 2] * coef[0] + roots[e, i, 3] * coef[1]
            if not (abs(q[1]) / tip_ref <= bound and abs(q[2]) / tip_ref <= bound and abs(q[3]) <= bound):
                ok = False
            lsum += obs_load[e, i]
        if not ok:
            return e
        load_mean[e] = lsum / m
        nt = m + nc
        # trapezoidal weights over [t_a, t_b] (cycle_weights)
        ta = min(max(t_a[e], rows[e, 0, 0]), rows[e, nt - 1, 0])
        tb = min(max(t_b[e], ta), rows[e, nt - 1, 0])
        w = np.zeros(nt)
        for i in range(nt - 1):
            s0 = rows[e, i, 0]
            s1 = rows[e, i + 1, 0]
            u = min(max(ta, s0), s1)
            v = min(max(tb, s0), s1)
            length = v - u
            dt = s1 - s0
            au = (u - s0) / dt
            av = (v - s0) / dt
            w[i] += length * (2.0 - au - av) * 0.5
            w[i + 1] += length * (au + av) * 0.5
        span = 0.0
        for i in range(nt):
            span += w[i]
        mean = np.zeros(5)  # tips L, R, platform gap, stresses L, R
        for i in range(nt):
            for c in range(3):
                mean[c] += w[i] * rows[e, i, 1 + c]
            mean[3] += w[i] * rows[e, i, 6]
            mean[4] += w[i] * rows[e, i, 7]
        for c in range(5):
            mean[c] /= span
        f = np.zeros(10)
        msl = 0.0
        msr = 0.0
        ssl = 0.0
        ssr = 0.0
        g = 2.0 / span
        for i in range(nt):
            dl = rows[e, i, 1] - mean[0]
            dr = rows[e, i, 2] - mean[1]
            dp = rows[e, i, 3] - mean[2]
            gl = rows[e, i, 6] - mean[3]
            gr = rows[e, i, 7] - mean[4]
            msl += w[i] * dl * dl
            msr += w[i] * dr * dr
            ssl += w[i] * gl * gl
            ssr += w[i] * gr * gr
            s1 = rows[e, i, 4]
            c1 = rows[e, i, 5]
            c2 = c1 * c1 - s1 * s1
            s2 = 2.0 * s1 * c1
            tl = g * w[i] * dl / tip_ref
            tr = g * w[i] * dr / tip_ref
            tp = g * w[i] * dp
            f[0] += tl * c1
            f[1] += tl * s1
            f[2] += tr * c1
            f[3] += tr * s1
            f[4] += tl * c2
            f[5] += tl * s2
            f[6] += tr * c2
            f[7] += tr * s2
            f[8] += tp * c1
            f[9] += tp * s1
        for c in range(10):
            feats[e, c] = f[c]
        ms[e, 0] = msl / span
        ms[e, 1] = msr / span
        mss[e, 0] = ssl / span
        mss[e, 1] = ssr / span
        for i in range(2):
            for j in range(8):
                carry[e, i, j] = rows[e, nt - 2 + i, j]
        n_carry[e] = 2
    return -1
