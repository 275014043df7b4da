"""The per-cycle simulation of a batch of envs: each env's cycle clock, its load schedule
played in the compiled core, its harmonic features, observation, reward terms and histories.

``SemiActiveDamperCycleEnv`` runs a batch of one and ``DamperCycleVectorEnv`` a batch of
``num_envs``, so the vector env's sub-envs are the single env, operation for operation.
No RNG here: the envs draw frequencies and contexts and hand them to ``begin``.
"""

from __future__ import annotations

import math

import numpy as np
from gymnasium import spaces

from ..physics import core
from ..physics.fields import MEAS
from ..physics.params import check_real
from ..physics.stress import STRESS_REF, root_dofs, root_stress_coefficients
from .actions import action_for_load, load_for_action
from .config import OBS_BOUND, PLATFORM_REF, TIP_REF, EnvConfig, check_bool
from .contexts import CONTEXT_NAMES
from .cycle import (
    FEATURE_BOUND,
    N_FEATURES,
    SAMPLE_FIELDS,
    _cycle_features,
    check_samples,
    harmonic_features,
    play_schedule_reference,
    sample_rows,
)
from .feedforward import (
    ESTIMATED_CONTEXT,
    ID_CYCLES,
    LEVEL_AVERAGE,
    LEVEL_EVERY,
    LIBRARIES,
    ContextIdentifyingTable,
    LevelAdaptiveTable,
    feedforward_table,
    gain_for_action,
    scaled_actions,
)
from .sim import OBS_FREQUENCY, OBS_LOAD, DamperSim, obs_space

__all__ = ["CycleBatch", "cycle_obs_space", "CONTROL_PERIOD", "LEVEL_FLOOR", "LEVEL_CEILING", "LEVEL_TIP_BOUND",
           "HISTORY_KEYS", "BRAKE_HISTORY_KEYS"]

#: period of the inner 1 ms control loop that plays the load schedule, s
CONTROL_PERIOD = 1.0e-3
#: ``level_normalized``: the response level is clipped to [LEVEL_FLOOR, LEVEL_CEILING] m (1 um:
#: far below any excited response; 20 m: the divergence guard's bound on a tip), and the tip
#: features in its units are within +-LEVEL_TIP_BOUND (provably +-2)
LEVEL_FLOOR, LEVEL_CEILING, LEVEL_TIP_BOUND = 1.0e-6, 20.0, 4.0
#: tolerance on the phase, in cycles, below which a 1 ms sample counts as past the wrap
#: (absorbs the rounding of the warm-up's clock, about 1e-14 cycles)
_WRAP_TOL = 1.0e-9
#: the per-sample histories of a cycle in ``info``, in order
HISTORY_KEYS = ("time_history", "tip_history", "root_stress_history", "radial_load_history",
                "load_command_history", "friction_force_history")
#: the histories that ``actuation="brake"`` adds: the wedge's force on the brake (N) and the
#: brake's status (1 stick, 2 slip+, 3 slip-); there ``load_command_history`` is the clamp command
BRAKE_HISTORY_KEYS = ("brake_force_history", "brake_state_history")


def _brake_histories(meas: np.ndarray) -> dict:
    """The brake's histories (``BRAKE_HISTORY_KEYS``) of measurement rows (..., len(MEAS))."""
    return dict(zip(BRAKE_HISTORY_KEYS, (meas[..., MEAS.brake_force].copy(), meas[..., MEAS.brake_status].copy())))
#: measurement columns the compiled features read: time, tips L/R, platform gap, phase sin, cos
_FEATURE_COLS = np.array([MEAS.time, MEAS.tips.start, MEAS.tips.start + 1, MEAS.relative_displacement,
                          MEAS.phase_sin, MEAS.phase_cos], dtype=np.int64)


def cycle_obs_space(cfg: EnvConfig, harmonics: int, level_normalized: bool) -> tuple[spaces.Box, int, int]:
    """The per-cycle observation space (``SemiActiveDamperCycleEnv``, Observation Space) and the
    indices of its load and frequency entries."""
    base = obs_space(False)  # the 1 ms env's bounds of its load and frequency
    n_act = 1 + 2 * harmonics
    n_ctx = len(CONTEXT_NAMES) if cfg.observe_context else 0
    n_lvl = 1 if level_normalized else 0
    n_obs = N_FEATURES + 1 + n_act + 1 + n_lvl + n_ctx
    low = np.full(n_obs, -FEATURE_BOUND, dtype=np.float32)
    high = np.full(n_obs, FEATURE_BOUND, dtype=np.float32)
    i_load = N_FEATURES
    low[i_load], high[i_load] = base.low[OBS_LOAD], base.high[OBS_LOAD]
    low[i_load + 1 : i_load + 1 + n_act] = -1.0
    high[i_load + 1 : i_load + 1 + n_act] = 1.0
    i_freq = i_load + 1 + n_act
    low[i_freq], high[i_freq] = base.low[OBS_FREQUENCY], base.high[OBS_FREQUENCY]
    if n_lvl:  # tips in units of the level (Cauchy-Schwarz: |a_h| <= 2 rms <= 2 level), the platform
        # in units of the level's share of TIP_REF, and log(level / TIP_REF)
        low[:8], high[:8] = -LEVEL_TIP_BOUND, LEVEL_TIP_BOUND
        low[8:10], high[8:10] = -FEATURE_BOUND * TIP_REF / LEVEL_FLOOR, FEATURE_BOUND * TIP_REF / LEVEL_FLOOR
        low[i_freq + 1], high[i_freq + 1] = math.log(LEVEL_FLOOR / TIP_REF), math.log(LEVEL_CEILING / TIP_REF)
    if n_ctx:
        low[i_freq + 1 + n_lvl :], high[i_freq + 1 + n_lvl :] = cfg.contexts.scale_bounds()
    return spaces.Box(low, high, dtype=np.float32), i_load, i_freq


class CycleBatch:
    """``n_env`` per-cycle envs over one ``DamperSim``: ``begin`` sets an env up after its reset
    draws, ``play`` runs one decision of the given envs (all in one compiled call per context
    model, then one for the features), and the arrays below hold each env's last cycle."""

    def __init__(self, cfg: EnvConfig, n_env: int, harmonics: int, effort_weight: float, stress_weight: float,
                 level_normalized: bool, feedforward=None, reward_blades: str = "sum", residual_scale: float = 1.0,
                 residual_gain: bool = False):
        self.cfg = cfg
        self.n_env = n_env
        self.harmonics = harmonics
        self.effort_weight = effort_weight
        self.stress_weight = stress_weight
        self.level_normalized = level_normalized
        self.reward_blades = reward_blades  # checked by the envs (REWARD_BLADES)
        self.sim = DamperSim(cfg, n_env)
        self.space, self.i_load, self.i_freq = cycle_obs_space(cfg, harmonics, level_normalized)
        self.n_act = 1 + 2 * harmonics
        self.coef = root_stress_coefficients(cfg.scenario)
        self.root_cols = np.array(root_dofs(cfg.scenario), dtype=np.int64)
        n = n_env
        self.phase = np.zeros(n)  # theta at the episode's t = 0, rad (about 1e-13)
        self.frequency = np.zeros(n)
        self.k = np.zeros(n, dtype=np.int64)  # 1 ms steps since reset
        self.cycle = np.zeros(n, dtype=np.int64)  # decisions played since reset, the reset's included
        self.prev = np.zeros((n, self.n_act))  # the action of the last cycle
        self.gain = np.ones(n)
        self.carry = np.zeros((n, 2, len(SAMPLE_FIELDS)))  # the last sample rows before the next cycle
        self.n_carry = np.ones(n, dtype=np.int64)  # how many of them: one after a reset, else two
        self._first = np.ones(n, dtype=np.int64)  # row of the last cycle's first new sample
        self.obs = np.zeros((n, self.space.shape[0]), dtype=np.float32)
        self.ms = np.zeros((n, 2))
        self.mss = np.zeros((n, 2))
        self.steps = np.zeros(n, dtype=np.int64)  # 1 ms steps of the last cycle
        self.vibration, self.effort, self.stress = np.zeros(n), np.zeros(n), np.zeros(n)
        self._feats = np.zeros((n, N_FEATURES))
        self._load = np.zeros(n)
        self._buf = None
        # each env's passive load, the command's reference: the sim's own array with contexts
        # (``set_context`` updates it in place), else the one value repeated; the brake's clamp
        # command has no reference (it does not load the wedge)
        if self.sim.brake:
            self._f_c = np.zeros(n)
        else:
            self._f_c = self.sim.f_c if np.ndim(self.sim.f_c) else np.full(n, self.sim.f_c)
        #: the ``feedforward`` table (``feedforward.FeedforwardTable``) or None
        if feedforward is not None and self.sim.brake:
            raise ValueError(f"feedforward={feedforward!r:.60} is a table of the force actuator's load schedules; "
                             "actuation='brake' sets a clamp force, so it takes feedforward=None")
        self.feedforward = feedforward_table(feedforward, harmonics, self.action_for_schedule)
        #: the level-adaptive table's state: each env's gain, its last LEVEL_AVERAGE 1x amplitudes
        #: (m) and its ceiling of the commanded load (N; max_load unless the table lowers it)
        self.adaptive = isinstance(self.feedforward, LevelAdaptiveTable)
        self.learned_gain = self.adaptive and self.feedforward.learned
        #: ``identify_lookup`` (and ``identify_lookup_mu_k``): each env's observations of its first cycles, its context estimate
        #: (NaN until identified), its library table (-1: the nominal one) and that table's action
        self.identifying = isinstance(self.feedforward, ContextIdentifyingTable)
        if self.identifying and (level_normalized or harmonics != 2):
            raise ValueError(f"feedforward={feedforward!r} reads the observations of harmonics=2 and "
                             f"level_normalized=False (got harmonics={harmonics}, level_normalized={level_normalized})")
        self.id_obs = np.zeros((n, ID_CYCLES + 1, self.space.shape[0]))
        self.ff_estimate = np.full((n, len(ESTIMATED_CONTEXT)), np.nan)
        self.ff_table = np.full(n, -1, dtype=np.int64)
        self.ff_action = np.zeros((n, self.n_act))
        #: the agent's action size: the schedule's n_act, or 1 (the gain) with feedforward="gain_lookup"
        self.n_agent = 1 if self.learned_gain else self.n_act
        if self.adaptive and level_normalized:
            raise ValueError(f"feedforward={feedforward!r} scales the loads by its own gain; it takes "
                             "level_normalized=False (got True)")
        #: the residual's bound: the played action is clip(table + residual_scale * action)
        self.residual_scale = check_real("residual_scale", residual_scale, 0.0, 1.0, high_open=False)
        if self.residual_scale != 1.0 and (self.feedforward is None or self.learned_gain):
            raise ValueError(f"residual_scale={residual_scale!r} bounds a residual on a feedforward table; it takes "
                             f"1.0 with feedforward={feedforward!r}, whose action is not a residual")
        #: the residual times the table's gain too (its loads then scale with the level, as the table's)
        self.residual_gain = check_bool("residual_gain", residual_gain)
        if self.residual_gain and not (self.identifying or (self.adaptive and not self.learned_gain)):
            names = ", ".join(repr(x) for x in (*LIBRARIES, "adaptive_lookup"))
            raise ValueError(f"residual_gain=True scales the residual by the gain of a table that scales its loads "
                             f"({names}); got feedforward={feedforward!r:.60}")
        self.ff_gain = np.ones(n)
        self.ff_level = np.ones(n)  # the last level estimate
        self.ff_amplitude = np.zeros((n, LEVEL_AVERAGE))
        self.clip_load = np.full(n, float(self.sim.max_load))

    # -------------------------------------------------------------------- reset
    def begin(self, i: int, frequency: float, start: str, ctx: dict | None) -> None:
        """Reset env ``i`` at ``frequency`` Hz (its context ``ctx`` already drawn, or None), with
        theta = 0 at the episode's t = 0; its reset's cycle is then ``play`` of ``prev[i]``."""
        sim, cfg = self.sim, self.cfg
        if ctx is not None:
            sim.set_context(i, ctx)
        # theta = omega t + phase; the warm-up ends at t_warm and the sim's clock restarts there
        substep = sim.model.substep
        n_warm = int(round(cfg.warmup / substep)) if (start == "settled" and cfg.warmup > 0) else 0
        t_warm = n_warm * substep
        phase0 = -math.remainder(2.0 * math.pi * frequency * t_warm, 2.0 * math.pi)
        sim.reset_index(i, frequency, phase0, start)
        self.phase[i] = math.remainder(float(sim.exc[i, 2]), 2.0 * math.pi)  # ~1e-13 rad
        self.frequency[i] = frequency
        self.k[i] = 0
        self.cycle[i] = 0
        self.prev[i] = self.passive_action(i)
        self.gain[i] = 1.0  # the reset's cycle plays the passive load as it is
        self.ff_gain[i] = self.feedforward.initial_gain if self.adaptive else 1.0
        self.ff_level[i] = self.ff_gain[i]
        self.clip_load[i] = self.sim.max_load
        if self.identifying:
            self.id_obs[i] = 0.0
            self.ff_estimate[i] = np.nan
            self.ff_table[i] = -1
        self.carry[i, 1] = sample_rows(sim.meas[i : i + 1], sim.states[i : i + 1, self.root_cols], self.coef)[0]
        self.n_carry[i] = 1

    def action_for_schedule(self, mean: float, cos=(), sin=()) -> np.ndarray:
        """The action whose schedule is ``mean + sum_k cos[k-1] cos k theta + sin[k-1] sin k theta`` (N)."""
        a = np.zeros(self.n_act)
        a[0] = action_for_load(mean, self.sim.max_load)
        for k, (c, s) in enumerate(zip(cos, sin), start=1):
            a[2 * k - 1] = 2.0 * c / self.sim.max_load
            a[2 * k] = 2.0 * s / self.sim.max_load
        return a

    def agent_actions(self, a: np.ndarray, rows: np.ndarray) -> np.ndarray:
        """The actions that the agent's actions ``a`` (len(rows), n_agent, already clipped to [-1, 1])
        play: ``a`` itself, or with a ``feedforward`` table, the table's action at each env's
        frequency plus ``a``, clipped (``damper_env.envs.feedforward``); with ``"gain_lookup"`` the
        table's action scaled by the gain that ``a`` sets."""
        if self.feedforward is None:
            return a
        ff = self.feedforward(self.frequency[rows])
        if self.identifying:
            known = self.ff_table[rows] >= 0
            ff[known] = self.ff_action[rows[known]]
            # the probe: until an env in the estimator's band has identified, its action is ignored,
            # so that the estimator sees the response to the nominal table it was trained on
            probing = (self.cycle[rows] <= ID_CYCLES) & self.feedforward.in_band(self.frequency[rows])
            if probing.any():
                a = np.where(probing[:, None], 0.0, a)
        if self.learned_gain:  # the agent's one number is the gain; nothing is added
            self.ff_gain[rows] = gain_for_action(a[:, 0])
            a = np.zeros_like(ff)
        if self.adaptive or self.identifying:
            ff = scaled_actions(ff, self.ff_gain[rows])
            self.clip_load[rows] = self.ff_gain[rows] * self.sim.max_load
        if self.residual_scale != 1.0:
            a = self.residual_scale * a
        if self.residual_gain:  # a change g * da of the action is g times da's loads (scaled_actions)
            a = self.ff_gain[rows][:, None] * a
        return np.clip(ff + a, -1.0, 1.0)

    def passive_action(self, i: int = 0) -> np.ndarray:
        """The action that holds env ``i``'s passive (centrifugal minus gravity) load, zero harmonics."""
        a = np.zeros(self.n_act)
        a[0] = float(np.clip(self.sim.passive_action(i), -1.0, 1.0))
        return a

    # ------------------------------------------------------------------- a cycle
    def steps_of(self, rows: np.ndarray) -> np.ndarray:
        """1 ms steps that the next decision of each env in ``rows`` runs (at least 1):
        to the first sample at or past theta = 2 pi (cycle + 1) (``SemiActiveDamperCycleEnv``,
        Cycle boundaries)."""
        j, ph, f = self.cycle[rows], self.phase[rows], self.frequency[rows]
        end = np.ceil((j + 1 - ph / (2 * math.pi)) / (f * CONTROL_PERIOD) - _WRAP_TOL).astype(np.int64)
        return np.maximum(1, end - self.k[rows])

    def window(self, rows: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(t_a, t_b) s of each env in ``rows``: the times theta wraps at the start and the end of
        its next decision."""
        omega = 2.0 * math.pi * self.frequency[rows]
        j, ph = self.cycle[rows], self.phase[rows]
        return (2.0 * math.pi * j - ph) / omega, (2.0 * math.pi * (j + 1) - ph) / omega

    def play(self, actions: np.ndarray, rows: np.ndarray) -> None:
        """One decision of the envs ``rows``: play ``actions`` (len(rows), n_act), clipped, as
        each env's load schedule over its next cycle; fill its features, observation, reward
        terms and histories."""
        a = np.asarray(actions, float).reshape(rows.size, self.n_act)
        n_steps, meas, roots, obs_load, cmds = self.physics(a, rows)
        n = self.n_env
        t_a = np.zeros(n)
        t_b = np.zeros(n)
        t_a[rows], t_b[rows] = self.window(rows)
        samples = np.empty((n, meas.shape[1] + 2, len(SAMPLE_FIELDS)))
        self._first[rows] = self.n_carry[rows]
        bad = _cycle_features(meas, roots, n_steps, rows, _FEATURE_COLS, self.coef, t_a, t_b, self.carry,
                              self.n_carry, samples, self._feats, self.ms, self.mss, self._load, obs_load, TIP_REF,
                              PLATFORM_REF, OBS_BOUND)
        if bad >= 0:
            raise core.DivergenceError(
                "a tip or platform sample is non-finite or beyond the physical range: the simulation diverged"
            )
        self.k[rows] += n_steps
        self.cycle[rows] += 1
        self.steps[rows] = n_steps
        self._rewards(a, rows)
        self.prev[rows] = a
        self._observe(rows)
        self._buf = (meas, samples, cmds)
        if self.adaptive and not self.learned_gain:
            self._adapt(rows)
        if self.identifying:
            self._identify(rows)

    def _identify(self, rows: np.ndarray) -> None:
        """``identify_lookup``'s update after a cycle of ``rows``: keep the observations of the
        reset's cycle and of the first ID_CYCLES decisions; after the last of them estimate the
        context and switch to the library's table for it (``ContextIdentifyingTable``)."""
        d = self.cycle[rows] - 1
        early = d <= ID_CYCLES
        self.id_obs[rows[early], d[early]] = self.obs[rows[early]]
        ff = self.feedforward
        due = rows[(d == ID_CYCLES) & ff.in_band(self.frequency[rows])]
        if due.size == 0:
            return
        est = ff.estimator(self.id_obs[due], self.frequency[due])
        self.ff_estimate[due] = est
        for i, e in zip(due, est):
            j, g = ff.choose(e)
            self.ff_table[i] = j
            self.ff_action[i] = ff.library_tables[j](self.frequency[i : i + 1])[0]
            self.ff_gain[i] = g

    def _adapt(self, rows: np.ndarray) -> None:
        """The level-adaptive table's update after a cycle of ``rows``: keep the larger blade's 1x
        tip amplitude, and every LEVEL_EVERY cycles since the reset set the gain to the level
        that the mean of the last LEVEL_AVERAGE explains (``LevelAdaptiveTable.next_gain``)."""
        c = self.cycle[rows]
        self.ff_amplitude[rows, (c - 1) % LEVEL_AVERAGE] = self.tip_amplitude_1x(rows)
        due = rows[(c % LEVEL_EVERY == 0) & (c >= LEVEL_EVERY)]
        if due.size:
            self.ff_level[due], self.ff_gain[due] = self.feedforward.next_gain(
                self.frequency[due], self.ff_amplitude[due].mean(axis=1), self.ff_gain[due], self.ff_level[due])

    def tip_amplitude_1x(self, rows: np.ndarray) -> np.ndarray:
        """The larger blade's 1x tip amplitude (m) over the last cycle of each env in ``rows``
        (from its harmonic features, about the cycle mean)."""
        f = self._feats[rows]
        return TIP_REF * np.maximum(np.hypot(f[:, 0], f[:, 1]), np.hypot(f[:, 2], f[:, 3]))

    def physics(self, a: np.ndarray, rows: np.ndarray):
        """The physics of ``play``: the schedules of ``a`` through the next cycle of each env in
        ``rows``, in one compiled call per context model (``core.play_cycles``). Returns the
        steps per env (len(rows),) and the padded per-step measurement rows, root columns,
        observed loads and commanded loads, (n_env, max steps, ...). The clocks are not moved."""
        sim = self.sim
        n_steps = self.steps_of(rows)
        cap = int(n_steps.max())
        n = self.n_env
        meas = np.empty((n, cap, len(MEAS)))
        roots = np.empty((n, cap, self.root_cols.size))
        obs_load = np.empty((n, cap))
        cmds = np.empty((n, cap))
        g = self.gain[rows]
        p0 = np.zeros(n)
        cs = np.zeros((n, self.harmonics))
        ss = np.zeros((n, self.harmonics))
        max_load = sim.max_load
        p0[rows] = load_for_action(a[:, 0], max_load) * g
        cs[rows] = 0.5 * max_load * a[:, 1::2] * g[:, None]
        ss[rows] = 0.5 * max_load * a[:, 2::2] * g[:, None]
        f_c = self._f_c
        pos = np.full(n, -1, dtype=np.int64)
        pos[rows] = np.arange(rows.size)
        for model, statics, obs_map, idx in sim._groups():
            sel = rows if idx is None else rows[np.isin(rows, idx)]
            if sel.size == 0:
                continue
            core.play_cycles(model, sim.states, sim.command, sim.exc, sim.cfg.substeps, sim.msq, sim.tip_mean,
                             sim.mean_rate, statics, sim.meas, obs_map, sim.obs, sim.dissipative, sim.semi_active,
                             f_c, p0, cs, ss, max_load, OBS_LOAD, self.root_cols, sel, n_steps[pos[sel]], meas, roots,
                             obs_load, cmds, self.clip_load)
        return n_steps, meas, roots, obs_load, cmds

    def play_reference(self, actions: np.ndarray, rows: np.ndarray) -> None:
        """``play`` the slow way, for a batch of one: the schedule through ``DamperSim.step`` one
        1 ms step at a time (``cycle.play_schedule_reference``) and the features in numpy
        (``sample_rows``, ``check_samples``, ``harmonic_features``), as the env computed them
        before the compiled path. The reference that ``play`` is tested against."""
        if self.n_env != 1 or rows.tolist() != [0]:
            raise ValueError(f"play_reference runs a batch of one env (rows [0]); got n_env={self.n_env}, rows={rows}")
        if self.adaptive:
            raise ValueError("play_reference clips at max_load; it does not play the level-adaptive table's ceiling")
        a = np.asarray(actions, float).reshape(1, self.n_act)
        n = int(self.steps_of(rows)[0])
        meas, roots, obs_load, cmds = play_schedule_reference(self.sim, a[0], n, list(self.root_cols),
                                                              float(self.gain[0]))
        new = sample_rows(meas, roots, self.coef)
        check_samples(new)
        t_a, t_b = self.window(rows)
        nc = int(self.n_carry[0])
        samples = np.concatenate([self.carry[0, 2 - nc :], new])
        feats = np.zeros(N_FEATURES)
        self.ms[0], self.mss[0] = harmonic_features(samples, float(t_a[0]), float(t_b[0]), feats)
        self._feats[0] = feats
        self._load[0] = obs_load.mean()
        self.carry[0] = samples[-2:]
        self._first[0], self.n_carry[0] = nc, 2
        self.k[0] += n
        self.cycle[0] += 1
        self.steps[0] = n
        self._rewards(a, rows)
        self.prev[rows] = a
        self._observe(rows)
        self._buf = (meas[None], samples[None], cmds[None])

    def _rewards(self, a: np.ndarray, rows: np.ndarray) -> None:
        """The reward terms of the cycle just played by ``rows`` (``SemiActiveDamperCycleEnv``, Rewards)."""
        ms, mss = self.ms[rows], self.mss[rows]
        if self.reward_blades == "max":  # the larger blade, twice: a symmetric response scores as with "sum"
            tip, root = 2.0 * ms.max(axis=1), 2.0 * mss.max(axis=1)
        else:
            tip, root = ms[:, 0] + ms[:, 1], mss.sum(axis=1)
        vib = -tip / TIP_REF**2
        eff = -self.effort_weight * np.sum((a - self.prev[rows]) ** 2, axis=1) if self.effort_weight \
            else np.zeros(rows.size)
        strs = -self.stress_weight * root / STRESS_REF**2 if self.stress_weight else np.zeros(rows.size)
        w = self.sim.reward_weight
        if w is not None:  # reward_normalization
            vib = vib * w[rows]
            strs = strs * w[rows]
        self.vibration[rows], self.effort[rows], self.stress[rows] = vib, eff, strs

    def _observe(self, rows: np.ndarray) -> None:
        """The observation rows of ``rows`` after their cycle."""
        lo, hi = self.space.low, self.space.high
        f = self.obs[rows]
        f[:, :N_FEATURES] = self._feats[rows]
        il, i_f = self.i_load, self.i_freq
        f[:, il] = np.clip(self._load[rows], lo[il], hi[il])
        f[:, i_f] = np.clip(self.sim.obs[rows, OBS_FREQUENCY], lo[i_f], hi[i_f])
        if self.level_normalized:
            # the response level: the larger tip's amplitude, sqrt(2 ms) (its amplitude in steady
            # harmonic motion), as a gain on TIP_REF; the next schedule's loads scale with it
            level = np.clip(np.sqrt(2.0 * self.ms[rows].max(axis=1)), LEVEL_FLOOR, LEVEL_CEILING)
            gain = level / TIP_REF
            self.gain[rows] = gain
            f[:, :N_FEATURES] /= gain.astype(np.float32)[:, None]
            f[:, i_f + 1] = np.log(gain)
        if self.cfg.observe_context:
            f[:, -len(CONTEXT_NAMES) :] = self.sim.observed_context()[rows]
        np.clip(f[:, :N_FEATURES], lo[:N_FEATURES], hi[:N_FEATURES], out=f[:, :N_FEATURES])
        f[:, il + 1 : il + 1 + self.n_act] = self.prev[rows]
        self.obs[rows] = f

    # -------------------------------------------------------------------- info
    def histories(self, i: int) -> dict:
        """Env ``i``'s per-sample histories of its last cycle (one row per 1 ms sample)."""
        meas, samples, cmds = self._buf
        m = int(self.steps[i])
        first = int(self._first[i])
        rows = samples[i, first : first + m]
        sim = self.sim
        return {
            "time_history": rows[:, 0].copy(),
            "tip_history": rows[:, 1:3].copy(),
            "root_stress_history": rows[:, 6:8].copy(),
            "radial_load_history": meas[i, :m, MEAS.radial_load].copy(),
            "load_command_history": cmds[i, :m].copy() if sim.semi_active else np.full(m, sim.passive_load(i)),
            "friction_force_history": meas[i, :m, MEAS.friction].copy(),
            **(_brake_histories(meas[i, :m]) if sim.brake else {}),
        }

    def batch_histories(self) -> dict:
        """Every env's histories of its last cycle, (n_env, max steps, ...), NaN past each env's
        ``steps`` (the cycles of a batch differ in length). After a ``play`` of some rows only,
        the other rows are not meaningful."""
        meas, samples, cmds = self._buf
        cap = meas.shape[1]
        n = self.n_env
        pad = np.arange(cap)[None, :] >= self.steps[:, None]  # (n, cap): past the env's cycle
        take = np.minimum(self._first[:, None] + np.arange(cap)[None, :], samples.shape[1] - 1)
        rows = np.take_along_axis(samples, take[:, :, None], axis=1)
        m = meas[:, :cap]
        sim = self.sim
        cmd = cmds[:, :cap].copy() if sim.semi_active else \
            np.repeat(np.array([sim.passive_load(i) for i in range(n)])[:, None], cap, axis=1)
        out = {
            "time_history": rows[:, :, 0],
            "tip_history": rows[:, :, 1:3],
            "root_stress_history": rows[:, :, 6:8],
            "radial_load_history": m[:, :, MEAS.radial_load].copy(),
            "load_command_history": cmd,
            "friction_force_history": m[:, :, MEAS.friction].copy(),
            **(_brake_histories(m) if sim.brake else {}),
        }
        for v in out.values():
            v[pad] = np.nan
        return out

    def trim(self, info: dict, i: int) -> dict:
        """One env's dict of a split ``batch_info`` with its histories cut to its own cycle."""
        m = int(self.steps[i])
        for k in HISTORY_KEYS + (BRAKE_HISTORY_KEYS if self.sim.brake else ()):
            info[k] = info[k][:m]
        info["cycle_steps"] = m
        info["cycle"] = int(info["cycle"])
        return info

    def info(self, i: int) -> dict:
        """The single env's info of env ``i`` (``SemiActiveDamperCycleEnv``, Info)."""
        info = self.sim.infos(row=i, reward_vibration=self.vibration, reward_effort=self.effort,
                              reward_stress=self.stress)
        del info["tip_amplitude_sq"]
        info["mean_square_tip"] = self.ms[i].copy()
        info["mean_square_root_stress"] = self.mss[i].copy()
        info["cycle_steps"] = int(self.steps[i])
        info["cycle"] = int(self.cycle[i] - 1)
        if self.adaptive or self.identifying:
            info["feedforward_gain"] = float(self.ff_gain[i])
        if self.identifying:
            est = self.ff_estimate[i]  # None until identified (a NaN would fail every equality check)
            info["context_estimate"] = None if np.isnan(est).any() else dict(zip(ESTIMATED_CONTEXT, est.tolist()))
            info["feedforward_table"] = int(self.ff_table[i])
        info.update(self.histories(i))
        return info

    def batch_info(self) -> dict:
        """Every env's info, batched on axis 0; the histories padded (``batch_histories``)."""
        info = self.sim.infos(reward_vibration=self.vibration, reward_effort=self.effort, reward_stress=self.stress)
        del info["tip_amplitude_sq"]
        info["mean_square_tip"] = self.ms.copy()
        info["mean_square_root_stress"] = self.mss.copy()
        info["cycle_steps"] = self.steps.copy()
        info["cycle"] = self.cycle - 1
        if self.adaptive or self.identifying:
            info["feedforward_gain"] = self.ff_gain.copy()
        if self.identifying:
            info["context_estimate"] = self.ff_estimate.copy()
            info["feedforward_table"] = self.ff_table.copy()
        info.update(self.batch_histories())
        return info
