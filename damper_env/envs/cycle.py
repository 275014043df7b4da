"""The per-cycle env's inner loop and cycle bookkeeping: where each cycle starts and ends, the
1 ms samples of a cycle played under a load schedule, and the cycle's harmonic features."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..physics import core
from ..physics.fields import MEAS
from ..physics.stress import _stress_pair
from .actions import action_for_load, load_for_action
from .config import OBS_BOUND, PLATFORM_REF, TIP_REF
from .sim import OBS_LOAD, DamperSim

__all__ = ["cycle_weights", "CycleClock", "play_schedule", "play_schedule_reference", "sample_rows", "check_samples", "harmonic_features",
           "FEATURE_BOUND", "N_FEATURES", "SAMPLE_FIELDS",
           "COL_TIME", "COL_TIPS", "COL_STRESS"]

#: tolerance on the phase, in cycles, below which a 1 ms sample counts as past the wrap
#: (absorbs the rounding of the warm-up's clock, about 1e-14 cycles)
_WRAP_TOL = 1.0e-9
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


@dataclass(frozen=True)
class CycleClock:
    """Where the cycles of an episode lie: decision j covers theta in [2 pi j, 2 pi (j + 1)),
    theta = omega t + ``phase``, run by the 1 ms steps from the first sample at or past its
    start to the first sample at or past its end (``SemiActiveDamperCycleEnv``, Cycle boundaries)."""

    phase: float  # theta at the episode's t = 0, rad (about 1e-13)
    frequency: float  # Hz
    control_period: float  # s

    def steps(self, j: int, k: int) -> int:
        """1 ms steps that decision ``j`` runs when ``k`` steps have run since reset (at least 1)."""
        end = math.ceil((j + 1 - self.phase / (2 * math.pi)) / (self.frequency * self.control_period) - _WRAP_TOL)
        return max(1, end - k)

    def window(self, j: int) -> tuple[float, float]:
        """(t_a, t_b) s: the times theta wraps at the start and the end of decision ``j``."""
        omega = 2.0 * math.pi * self.frequency
        return (2.0 * math.pi * j - self.phase) / omega, (2.0 * math.pi * (j + 1) - self.phase) / omega


def play_schedule(sim: DamperSim, a: np.ndarray, n: int, root_cols: list[int], gain: float = 1.0):
    """Play the action's load schedule through env 0 of ``sim`` for ``n`` 1 ms steps.

    Each step commands P(theta) = g (P0 + sum_k (c_k cos k theta + s_k sin k theta)), clipped to
    [0, max_load], at the phase of the step's start, with g = ``gain`` (1: the action's loads
    as they are; ``level_normalized``: the response level). Returns the measurement rows (n,
    len(MEAS)), the root columns ``root_cols`` of the state (n, 4), obs 4 (n,) and the
    commanded total loads (n,), each at the end of each step.

    The whole cycle runs in one compiled call (``core.play_cycle``), which computes what
    ``play_schedule_reference`` computes through ``DamperSim.step`` one step at a time.
    """
    max_load = sim.max_load
    p0, cs, ss, meas, roots, obs_load, cmds = _schedule_buffers(a, n, root_cols, gain, max_load)
    model, statics, obs_map, _ = next(sim._groups())
    f_c = sim.passive_load(0)
    cmd = np.zeros(1) if sim.semi_active else sim.command
    core.play_cycle(model, sim.states, cmd, sim.exc, sim.cfg.substeps, sim.msq, sim.tip_mean, sim.mean_rate, statics,
                    sim.meas, obs_map, sim.obs, sim.dissipative, sim.semi_active, f_c, float(p0), cs, ss, max_load,
                    OBS_LOAD, root_cols, meas, roots, obs_load, cmds)
    if sim.semi_active:
        sim.command = cmd
    return meas, roots, obs_load, cmds


def _schedule_buffers(a, n: int, root_cols, gain: float, max_load: float):
    """The schedule's coefficients (P0, c_k, s_k in N, times ``gain``) and the output arrays of
    ``n`` steps."""
    p0 = load_for_action(a[0], max_load) * gain
    cs = 0.5 * max_load * a[1::2] * gain
    ss = 0.5 * max_load * a[2::2] * gain
    return p0, cs, ss, np.empty((n, len(MEAS))), np.empty((n, len(root_cols))), np.empty(n), np.empty(n)


def play_schedule_reference(sim: DamperSim, a: np.ndarray, n: int, root_cols: list[int], gain: float = 1.0):
    """``play_schedule`` one 1 ms step at a time through ``DamperSim.step``: the slow reference
    the compiled loop is tested against (``tests/envs/test_per_cycle.py``); same arguments
    and returns."""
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
