"""Gymnasium env: one decision per excitation cycle, the load schedule's harmonics as the action."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from ..physics import core
from ..physics.params import check_real

# moved to damper_env.physics.stress; re-exported for existing imports
from ..physics.stress import STRESS_REF, _stress_pair, root_stress, root_stress_coefficients  # noqa: F401
from .render import RenderMixin
from .semi_active import (
    OBS_BOUND,
    PLATFORM_REF,
    TIP_REF,
    DamperSim,
    EnvConfig,
    _obs_space,
    _reset_options,
    make_config,
)

__all__ = [
    "SemiActiveDamperCycleEnv",
    "root_stress_coefficients",
    "root_stress",
    "cycle_weights",
    "CONTROL_PERIOD",
    "HARMONICS_ALLOWED",
]

#: period of the inner 1 ms control loop that plays the load schedule, s
CONTROL_PERIOD = 1.0e-3
#: accepted values of ``harmonics`` (number of load harmonics the action sets)
HARMONICS_ALLOWED = (1, 2, 3)
#: lowest accepted excitation frequency, Hz: a decision spans at most 1000 control periods (1 s)
MIN_FREQUENCY = 1.0
#: tolerance on the phase, in cycles, below which a 1 ms sample counts as past the wrap
#: (absorbs the rounding of the warm-up's clock, about 1e-14 cycles)
_WRAP_TOL = 1.0e-9
#: bound of the tip and platform harmonic features: |a_h| <= 2 max|x - mean| <= 4 max|x|,
#: with |x| / TIP_REF and |w_L - w_R| / PLATFORM_REF at most OBS_BOUND (else DivergenceError)
FEATURE_BOUND = 4.0 * OBS_BOUND
#: features of one cycle: 1x and 2x cos/sin of both tips, 1x cos/sin of the platform gap
_N_TIP_FEATURES = 8
_N_REL_FEATURES = 2


# ------------------------------------------------------------------- cycle integration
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


def _allowed_values(name: str, value, allowed) -> int:
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)) or value not in allowed:
        raise ValueError(f"{name}={value!r} must be an int, one of {list(allowed)}")
    return int(value)


class SemiActiveDamperCycleEnv(RenderMixin, gym.Env):
    """The blade pair of ``SemiActiveDamper-v0`` with one decision per excitation cycle:
    each action sets the mean and the first harmonics of the damper's radial load over the
    next cycle, locked to the engine-order phase.

    ## Description
    The physics is that of ``damper_env/SemiActiveDamper-v0`` (two Timoshenko blades
    coupled by an underplatform wedge damper; see ``SemiActiveDamperEnv``), run by the same
    ``DamperSim`` with a 1 ms control period. This env puts a higher-harmonic-control
    loop around it, as in helicopter HHC: once per excitation cycle the agent chooses a
    load schedule in the engine-order phase theta (obs 5-6 of the 1 ms sim),

        P(theta) = P0 + sum_{k=1..H} (c_k cos k theta + s_k sin k theta),  clipped to [0, max_load],

    which the inner loop commands every 1 ms (sampled at the start of each 1 ms period,
    as the 1 ms env's controllers are) for one cycle. The agent then sees per-cycle
    harmonic features of the response in the same frame. An episode is about 48
    decisions instead of 2000, and a discount of 0.9-0.95 per decision spans the 1 s
    (about 23 cycles) the response takes to settle after a change of the load law.

    **Cycle boundaries.** The reset sets the excitation phase so that theta = 0 at the
    episode's t = 0. Decision j then covers theta in [2 pi j, 2 pi (j + 1)): it runs the
    1 ms steps from the first sample at or past theta = 2 pi j to the first sample at or
    past 2 pi (j + 1), i.e. ``ceil((j + 1) / (f * 1 ms)) - ceil(j / (f * 1 ms))`` steps
    (43 or 44 at 23 Hz), so every decision ends within one 1 ms step of phase after the
    wrap (at most 2 pi f * 1 ms, 0.14 rad at 23 Hz) and the boundaries never drift.

    ## Action Space
    ``Box(-1, 1, (1 + 2 H,), float32)``, H = ``harmonics`` (default 2, so 5):
    ``(a0, a_c1, a_s1, ..., a_cH, a_sH)`` with ``P0 = (a0 + 1) / 2 * max_load`` and
    ``c_k = a_ck * max_load / 2``, ``s_k = a_sk * max_load / 2`` (``max_load`` is the
    scenario's actuator range, ``sim.max_load``: 23.7 kN by default). Each 1 ms the inner
    loop sends the 1 ms sim the action ``2 P(theta) / max_load - 1`` (its
    ``command_from_action`` convention). With zero harmonics, ``a0 =
    sim.action_for_total_load(L)`` holds the constant load L; the synchronous law
    N0 + A cos(theta + phi) of ``agents.controllers.SynchronousModulation`` is
    ``c1 = A cos(phi), s1 = -A sin(phi)``. Finite actions outside [-1, 1] are clipped; NaN
    or inf raise ``ValueError``. With ``actuation="passive"`` the action is accepted and
    ignored (the damper carries its own centrifugal load).

    ## Observation Space
    ``Box(low, high, (17,), float32)`` for H = 2 (``13 + 2 H`` in general). All harmonic
    features are over the last cycle [t_j, t_j+1] (theta from 2 pi j to 2 pi (j + 1)),
    from the 1 ms samples with the trapezoidal rule cut at the exact wrap times
    (``cycle_weights``): for a signal x with cycle mean m,
    ``a_h = 2/T int (x - m) cos(h theta) dt`` and ``b_h = 2/T int (x - m) sin(h theta) dt``,
    so x = m + a_1 cos theta + b_1 sin theta + ... . The first observation (after reset)
    is that of one cycle run under the passive load.

    | idx | feature | units / scaling | bounds |
    |-----|---------|-----------------|--------|
    | 0-1 | left tip (absolute), 1x cos, sin | m / TIP_REF (2 mm) | +-4e4 |
    | 2-3 | right tip (absolute), 1x cos, sin | m / TIP_REF | +-4e4 |
    | 4-5 | left tip, 2x cos, sin | m / TIP_REF | +-4e4 |
    | 6-7 | right tip, 2x cos, sin | m / TIP_REF | +-4e4 |
    | 8-9 | platform relative displacement w_L - w_R (obs 0 of the 1 ms env), 1x cos, sin | m / PLATFORM_REF (1e-4 m) | +-4e4 |
    | 10 | cycle mean of the achieved total radial load (obs 4 of the 1 ms env) | 2 P / P_max - 1 | [-1, 1] |
    | 11 to 11 + 2H (11-15) | previous action (the reset's: the passive load's ``a0``, zero harmonics) | as the action | [-1, 1] |
    | 12 + 2H (16) | excitation frequency (obs 7 of the 1 ms env) | band mapped to [-1, 1] | as obs 7 |

    The bounds hold provably: the weights are non-negative and sum to T, so
    ``|a_h| <= 2 max |x - m| <= 4 max |x|``, and a cycle in which a scaled tip or platform
    sample exceeds ``OBS_BOUND`` (1e4) raises ``damper_env.physics.DivergenceError``; the
    load and frequency are cycle means and copies of 1 ms observations within their declared
    bounds (clipped against float32 rounding).

    ## Rewards
    ``reward = vibration + effort``, ``vibration = -(ms_L + ms_R) / TIP_REF^2`` with
    ``ms = 1/T int (x - m)^2 dt`` over the cycle, x the *absolute* tip displacement of each
    blade sampled every 1 ms (trapezoidal rule as above) and m its cycle mean. In steady
    harmonic motion of amplitudes X_L, X_R this is ``-(X_L^2 + X_R^2) / (2 TIP_REF^2)``,
    the scale of the 1 ms env's per-step reward (-2 or so for the passive optimum at
    resonance); higher harmonics count with their mean square. Against the frequency-domain solution
    of the stuck, load-modulated pair (``tests/envs/test_per_cycle.py``) the steady reward
    is within 1e-5 and the 1x features within 3e-5 of the amplitude.
    ``effort = -effort_weight * sum_i (a_i - a_prev_i)^2`` (default weight 0). With
    ``stress_weight`` w_s > 0 a third term counts the root bending stress the same way,
    ``stress = -w_s (mss_L + mss_R) / STRESS_REF^2``, mss the mean square of each blade's
    root stress (``root_stress``) about its cycle mean and ``STRESS_REF`` = 20 MPa (about
    the root stress of a 2 mm tip amplitude in the first bending pair), so w_s = 1 weighs
    the root as much as the tips. The terms are in ``info`` (``reward_vibration``,
    ``reward_effort``, ``reward_stress``).

    ## Starting State
    As the 1 ms env: the damper seated and the pair run for ``warmup`` s (2 s) under the
    passive load (``start="settled"``), or the static rest state (``start="rest"``);
    then one cycle under the passive load fills the first observation, so the first
    decision starts at t = T. The excitation frequency is drawn as in the 1 ms env (same
    RNG stream: ``reset(seed=s)`` draws the same frequency there and here), or set by
    ``excitation_frequency`` or ``reset(options={"excitation_frequency": f})``. The
    excitation phase is not drawn but set so that theta = 0 at t = 0 (the 1 ms env's phase
    draw is still made and discarded, to keep the RNG streams alike).

    ## Episode End
    No termination. Truncation after ``max_episode_steps`` = 48 decisions (about 2 s:
    2.0 s at 23.5 Hz, 1.7 s at 29 Hz), as the 1 ms env's 2000 steps. Measured at 23.5 and
    24 Hz from the settled passive start, after a step of the load law (constant loads of
    the 0.1 and 0.35 kg dampers, the damper released, a 1x modulation of 30 % / 20 % of the
    passive load): the per-cycle reward is within 1 % of its new steady value after 14-35
    cycles (44 for the released damper, lightly damped at resonance). So an episode shows
    the settled effect of a law change in most cases, and a discount of 0.9-0.95 per
    decision (horizon 10-20 cycles) covers most of the transient. A diverging simulation
    raises ``damper_env.physics.DivergenceError``.

    ## Info
    End of step, as the 1 ms env: ``time`` (s), ``tip_displacement`` (absolute L/R, m),
    ``tip_dynamic``, ``normal_force``, ``friction_force`` (N, faces L/R), ``radial_load``
    (total, N), ``actuator_command`` (N), ``excitation_frequency`` (Hz), ``actuator_work``
    (J since reset), ``energy`` {``input``, ``friction`` (L/R), ``material``, ``stored``}
    (J since reset), ``reward_vibration``, ``reward_effort``, ``reward_stress``. Over the step, one row per
    1 ms sample (the ends of the n control periods of the step): ``tip_history`` (n, 2) m
    (absolute; its last row is ``tip_displacement``), ``time_history`` (n,) s,
    ``root_stress_history`` (n, 2) Pa (``root_stress``), ``radial_load_history`` (n,) N
    (achieved total), ``load_command_history`` (n,) N (commanded total),
    ``friction_force_history`` (n, 2) N. Also ``cycle_steps`` (n), ``cycle`` (index of
    the decision since reset, the reset's cycle being 0), ``mean_square_tip`` (ms_L,
    ms_R, m^2) and ``mean_square_root_stress`` (mss_L, mss_R, Pa^2).

    ## Arguments
    ``gymnasium.make("damper_env/SemiActiveDamperCycle-v0", **kwargs)`` with the 1 ms
    env's ``damper_mass`` (kg, default 0.2), ``excitation_frequency`` (Hz or None; at least
    1 Hz here: a decision spans at most 1000 control periods), ``excitation_amplitude``
    (N/m), ``actuation`` (``"semi-active"``, ``"dissipative"``: the load schedule is played
    through the strictly dissipative actuator, at the 1 ms env's 0.125 ms substep, or
    ``"passive"``), ``n_elements``, ``start``,
    ``warmup`` (s), ``resonance_fraction``, ``physics`` (dict of overrides), and its own
    ``harmonics`` (1, 2 or 3; default 2), ``effort_weight`` (>= 0, default 0) and
    ``stress_weight`` (>= 0, default 0),
    ``render_mode`` (``"rgb_array"``, ``"human"`` or None: one frame per decision, the
    state at its end). The control period is fixed at 1 ms. Bad values raise
    ``ValueError`` naming the argument, the value and what is allowed; unknown arguments
    raise ``TypeError``.

    ## Version History
    * v0: initial version.
    """

    metadata = {"render_modes": ["rgb_array", "human"], "render_fps": 24}

    def __init__(
        self,
        damper_mass: float = 0.2,
        excitation_frequency: float | None = None,
        excitation_amplitude: float | None = None,
        actuation: str = "semi-active",
        n_elements: int = 6,
        start: str = "settled",
        warmup: float = 2.0,
        resonance_fraction: float = 0.0,
        physics: dict | None = None,
        harmonics: int = 2,
        effort_weight: float = 0.0,
        stress_weight: float = 0.0,
        render_mode: str | None = None,
    ):
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode={render_mode!r} must be one of {self.metadata['render_modes']} or None")
        self.harmonics = _allowed_values("harmonics", harmonics, HARMONICS_ALLOWED)
        self.effort_weight = check_real("effort_weight", effort_weight, 0.0, None, low_open=False)
        self.stress_weight = check_real("stress_weight", stress_weight, 0.0, None, low_open=False)
        self.cfg: EnvConfig = make_config(
            damper_mass=damper_mass, excitation_frequency=excitation_frequency,
            excitation_amplitude=excitation_amplitude, actuation=actuation, n_elements=n_elements,
            control_period=CONTROL_PERIOD, start=start, warmup=warmup, resonance_fraction=resonance_fraction,
            physics=physics,
        )
        if excitation_frequency is not None:
            check_real("excitation_frequency", excitation_frequency, MIN_FREQUENCY, None, low_open=False)
        self.render_mode = render_mode
        self.sim = DamperSim(self.cfg, 1)
        self.frequency_band = self.cfg.frequency_band
        n_act = 1 + 2 * self.harmonics
        self.action_space = spaces.Box(-1.0, 1.0, shape=(n_act,), dtype=np.float32)
        base = _obs_space(False)  # the 1 ms env's bounds of its load (4) and frequency (7)
        n_obs = _N_TIP_FEATURES + _N_REL_FEATURES + 1 + n_act + 1
        low = np.full(n_obs, -FEATURE_BOUND, dtype=np.float32)
        high = np.full(n_obs, FEATURE_BOUND, dtype=np.float32)
        i_load = _N_TIP_FEATURES + _N_REL_FEATURES
        low[i_load], high[i_load] = base.low[4], base.high[4]
        low[i_load + 1 : i_load + 1 + n_act] = -1.0
        high[i_load + 1 : i_load + 1 + n_act] = 1.0
        low[-1], high[-1] = base.low[7], base.high[7]
        self.observation_space = spaces.Box(low, high, dtype=np.float32)
        self._i_load = i_load
        self._coef = root_stress_coefficients(self.cfg.scenario)
        self._ne = self.cfg.scenario.n_elements
        self._renderer = None
        self._act1 = np.zeros(1)
        self._prev = np.zeros(n_act)
        self._cycle = 0
        self._k = 0  # 1 ms steps since reset
        self._carry = None
        self._obs = np.zeros(n_obs, dtype=np.float32)
        self._mss = np.zeros(2)

    @property
    def model(self):
        return self.sim.model

    @property
    def max_load(self) -> float:
        return float(self.sim.max_load)

    def passive_action(self) -> np.ndarray:
        """The action that holds the passive (centrifugal minus gravity) load, zero harmonics."""
        a = np.zeros(self.action_space.shape[0])
        a[0] = float(np.clip(self.sim.action_for_total_load(self.sim.f_c), -1.0, 1.0))
        return a

    def action_for_schedule(self, mean: float, cos=(), sin=()) -> np.ndarray:
        """The action whose schedule is ``mean + sum_k cos[k-1] cos k theta + sin[k-1] sin k theta`` (N)."""
        a = np.zeros(self.action_space.shape[0])
        a[0] = 2.0 * mean / self.max_load - 1.0
        for k, (c, s) in enumerate(zip(cos, sin), start=1):
            a[2 * k - 1] = 2.0 * c / self.max_load
            a[2 * k] = 2.0 * s / self.max_load
        return a

    # ------------------------------------------------------------------------ reset
    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        cfg = self.cfg
        freq, start = _reset_options(cfg, options, self.np_random)
        freq = check_real("excitation_frequency", freq, MIN_FREQUENCY, None, low_open=False)
        self.np_random.uniform(0.0, 2 * np.pi)  # the 1 ms env's phase draw, unused here
        # theta = omega t + phase; the warm-up ends at t_warm and the sim's clock restarts there
        n_warm = int(round(cfg.warmup / self.sim.model.substep)) if (start == "settled" and cfg.warmup > 0) else 0
        t_warm = n_warm * self.sim.model.substep
        phase0 = -math.remainder(2.0 * math.pi * freq * t_warm, 2.0 * math.pi)
        sim = self.sim
        sim.reset_index(0, freq, phase0, start)
        self._phase = math.remainder(float(sim.exc[0, 2]), 2.0 * math.pi)  # ~1e-13 rad
        self._cpk = freq * CONTROL_PERIOD  # cycles per 1 ms step
        self._cycle = 0
        self._k = 0
        self._prev = self.passive_action()
        m = sim.meas[0]
        self._carry = self._sample_row(m, self._stress_now())[None, :]
        # one cycle under the passive load: the first observation's features
        self._run_cycle(self._prev, record=False)
        info = self._info(0.0, 0.0, 0.0)
        if self.render_mode == "human":
            self.render()
        return self._obs.copy(), info

    # ------------------------------------------------------------------------- step
    def step(self, action):
        a = _check_action(action, self.action_space.shape[0])
        ms = self._run_cycle(a, record=True)
        vib = -(ms[0] + ms[1]) / TIP_REF**2
        eff = -self.effort_weight * float(np.sum((a - self._prev) ** 2)) if self.effort_weight else 0.0
        strs = -self.stress_weight * float(self._mss.sum()) / STRESS_REF**2 if self.stress_weight else 0.0
        self._prev = a
        self._fill_prev()
        info = self._info(vib, eff, strs)
        if self.render_mode == "human":
            self.render()
        return self._obs.copy(), float(vib + eff + strs), False, False, info

    # ----------------------------------------------------------------- inner loop
    # sample row: time, tip L, tip R, rel (scaled), sin, cos, root stress L, R (Pa)
    @staticmethod
    def _sample_row(m, stress) -> np.ndarray:
        return np.array([m[18], m[19], m[20], m[0] / PLATFORM_REF, m[5], m[6], stress[0], stress[1]])

    def _stress_now(self) -> np.ndarray:
        return root_stress(self.sim.states[:1], self.cfg.scenario, self._coef)[0]

    def _cycle_steps(self) -> int:
        j = self._cycle
        end = math.ceil((j + 1 - self._phase / (2 * math.pi)) / self._cpk - _WRAP_TOL)
        return max(1, end - self._k)

    def _run_cycle(self, a: np.ndarray, record: bool) -> np.ndarray:
        sim = self.sim
        n = self._cycle_steps()
        max_load = sim.max_load
        h = self.harmonics
        p0 = 0.5 * (a[0] + 1.0) * max_load
        cs = 0.5 * max_load * a[1::2]
        ss = 0.5 * max_load * a[2::2]
        rows = np.empty((n, 8))
        loads = np.empty(n)
        obs4 = np.empty(n)
        cmds = np.empty(n)
        fric = np.empty((n, 2))
        states = np.empty((n, 4))
        ne = self._ne
        cols = [0, 1, 2 * ne, 2 * ne + 1]
        m = sim.meas[0]
        act = self._act1
        for i in range(n):
            s1, c1 = m[5], m[6]
            load = p0 + cs[0] * c1 + ss[0] * s1
            if h > 1:
                ck, sk = c1, s1
                for k in range(1, h):
                    ck, sk = ck * c1 - sk * s1, sk * c1 + ck * s1
                    load += cs[k] * ck + ss[k] * sk
            load = min(max(load, 0.0), max_load)
            cmds[i] = load
            act[0] = 2.0 * load / max_load - 1.0
            sim.step(act)
            m = sim.meas[0]
            rows[i, 0] = m[18]
            rows[i, 1] = m[19]
            rows[i, 2] = m[20]
            rows[i, 3] = m[0] / PLATFORM_REF
            rows[i, 4] = m[5]
            rows[i, 5] = m[6]
            loads[i] = m[4]
            obs4[i] = sim.obs[0, 4]
            fric[i] = m[9:11]
            states[i] = sim.states[0, cols]
        rows[:, 6:8] = _stress_pair(states[:, 0], states[:, 1], states[:, 2], states[:, 3], self._coef)
        self._k += n
        # divergence guard: keeps the features within their declared bounds
        if not (np.abs(rows[:, 1:3]).max() / TIP_REF <= OBS_BOUND and np.abs(rows[:, 3]).max() <= OBS_BOUND):
            raise core.DivergenceError(
                "a tip or platform sample is non-finite or beyond the physical range: the simulation diverged"
            )
        # the cycle [t_a, t_b] between two wraps of theta, over the carried and the new samples
        j = self._cycle
        omega = 2.0 * math.pi * sim.frequency[0]
        t_a = (2.0 * math.pi * j - self._phase) / omega
        t_b = (2.0 * math.pi * (j + 1) - self._phase) / omega
        allr = np.concatenate([self._carry, rows])
        w = cycle_weights(allr[:, 0], t_a, t_b)
        span = float(w.sum())
        x = allr[:, 1:4]
        mean = w @ x / span
        dx = x - mean
        ms = w @ (dx[:, :2] ** 2) / span
        sg = allr[:, 6:8]
        self._mss = w @ ((sg - w @ sg / span) ** 2) / span
        s1, c1 = allr[:, 4], allr[:, 5]
        c2, s2 = c1 * c1 - s1 * s1, 2.0 * s1 * c1
        wd = (2.0 / span) * w[:, None] * dx
        f = self._obs
        tips = wd[:, :2] / TIP_REF
        f[0:2] = tips[:, 0] @ c1, tips[:, 0] @ s1
        f[2:4] = tips[:, 1] @ c1, tips[:, 1] @ s1
        f[4:6] = tips[:, 0] @ c2, tips[:, 0] @ s2
        f[6:8] = tips[:, 1] @ c2, tips[:, 1] @ s2
        f[8:10] = wd[:, 2] @ c1, wd[:, 2] @ s1
        lo, hi = self.observation_space.low, self.observation_space.high
        il = self._i_load
        f[il] = np.clip(obs4.mean(), lo[il], hi[il])
        f[-1] = np.clip(sim.obs[0, 7], lo[-1], hi[-1])
        np.clip(f[:10], -FEATURE_BOUND, FEATURE_BOUND, out=f[:10])  # float32 rounding at the bound only
        self._fill_prev()
        self._carry = allr[-2:].copy()
        self._cycle = j + 1
        self._hist = {
            "time_history": rows[:, 0].copy(),
            "tip_history": rows[:, 1:3].copy(),
            "root_stress_history": rows[:, 6:8].copy(),
            "radial_load_history": loads,
            "load_command_history": cmds if sim.semi_active else np.full(n, sim.f_c),
            "friction_force_history": fric,
        }
        self._ms = ms
        return ms

    def _fill_prev(self):
        il = self._i_load
        self._obs[il + 1 : il + 1 + self._prev.size] = self._prev

    def _info(self, vib: float, eff: float, strs: float) -> dict:
        info = self.sim.info(0, {"reward_vibration": float(vib), "reward_effort": float(eff),
                                 "reward_stress": float(strs)})
        del info["tip_amplitude_sq"]
        info["mean_square_tip"] = np.asarray(self._ms, float).copy()
        info["mean_square_root_stress"] = np.asarray(self._mss, float).copy()
        info["cycle_steps"] = int(self._hist["time_history"].size)
        info["cycle"] = int(self._cycle - 1)
        info.update(self._hist)
        return info

    # ----------------------------------------------------------------------- render


def _check_action(action, n: int) -> np.ndarray:
    """The action as a clipped float64 (n,) array; ``TypeError``/``ValueError`` naming it."""
    allowed = f"a finite real int/float array of {n} elements, shape ({n},) or (1, {n}); clipped to [-1, 1]"
    if isinstance(action, (str, bytes, dict)) or action is None:
        raise TypeError(f"action={action!r} is a {type(action).__name__}; allowed: {allowed}")
    a = action if isinstance(action, np.ndarray) else np.asarray(action)
    if a.dtype.kind not in "fiu":
        raise TypeError(f"action={action!r} has dtype {a.dtype}; allowed: {allowed}")
    if a.size != n or a.ndim > 2 or (a.ndim == 2 and a.shape[0] != 1):
        raise ValueError(f"action has shape {a.shape}; allowed: {allowed}")
    a = a.reshape(n).astype(np.float64)
    if not np.all(np.isfinite(a)):
        raise ValueError(f"action={a.tolist()} is not finite (NaN or inf); allowed: {allowed}")
    return np.clip(a, -1.0, 1.0)
