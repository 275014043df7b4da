"""The batched simulation under every env: ``DamperSim``, the 1 ms observation, the reward and the info."""

from __future__ import annotations

import math
import weakref

import numpy as np
from gymnasium import spaces

from ..physics import core, state
from ..physics.fields import MEAS
from ..physics.model import DamperModel, build_model
from .actions import action_for_load, load_for_action
from .config import (
    FREQ_BOUND,
    OBS_BOUND,
    OMEGA_REF,
    PLATFORM_REF,
    TIP_MEAN_TIME,
    TIP_REF,
    EnvConfig,
    load_range,
)
from .contexts import CONTEXT_NAMES, matrix_scenario, nominal_context

__all__ = ["DamperSim", "obs_space", "split_infos", "OBS_FIELDS", "PRIVILEGED_FIELDS"]

#: the 1 ms observation, entry by entry: the measurement (``fields.MEAS_FIELDS``) each scales
OBS_FIELDS = ("relative_displacement", "relative_velocity", "tip_dynamic_left", "tip_dynamic_right", "radial_load",
              "phase_sin", "phase_cos", "excitation_frequency")
#: the privileged extras that follow OBS_FIELDS with ``privileged=True``
PRIVILEGED_FIELDS = ("normal_left", "normal_right", "friction_left", "friction_right", "status_left", "status_right")
#: observation indices of the achieved load, the excitation phase (sin, cos) and the frequency
#: (the vibration signals are the entries before OBS_LOAD)
OBS_LOAD = OBS_FIELDS.index("radial_load")
OBS_SIN = OBS_FIELDS.index("phase_sin")
OBS_COS = OBS_FIELDS.index("phase_cos")
OBS_FREQUENCY = OBS_FIELDS.index("excitation_frequency")


def obs_space(privileged: bool, contexts=None) -> spaces.Box:
    """The 1 ms observation space (``SemiActiveDamperEnv``, Observation Space); ``contexts``: the
    ``ContextSpec`` of an env with ``observe_context=True``, whose scaled context is appended."""
    n_obs = len(OBS_FIELDS)
    n = n_obs + (len(PRIVILEGED_FIELDS) if privileged else 0)
    if contexts is not None:
        base = obs_space(privileged)
        c_lo, c_hi = contexts.scale_bounds()
        return spaces.Box(np.concatenate([base.low, c_lo.astype(np.float32)]),
                          np.concatenate([base.high, c_hi.astype(np.float32)]), dtype=np.float32)
    low = np.full(n, -OBS_BOUND, dtype=np.float32)
    high = np.full(n, OBS_BOUND, dtype=np.float32)
    low[OBS_LOAD : OBS_COS + 1] = -1.0
    high[OBS_LOAD : OBS_COS + 1] = 1.0
    low[OBS_FREQUENCY] = -FREQ_BOUND
    high[OBS_FREQUENCY] = FREQ_BOUND
    if privileged:
        # normal forces too: N = k_n p + c_n dp/dt of a face closed over a substep can end it
        # slightly below 0 (the face opens in the next one)
        low[n_obs:] = -2.0
        high[n_obs:] = 2.0
        i_status = n_obs + PRIVILEGED_FIELDS.index("status_left")
        low[i_status:] = 0.0
        high[i_status:] = 1.0
    return spaces.Box(low, high, dtype=np.float32)


def _obs_map(cfg: EnvConfig, sc=None) -> tuple:
    """(measurement columns, scales, offsets) of the observation: obs = meas[:, idx] * scale + offset.

    ``sc``: the scenario of a context (default the config's); it sets the friction scaling
    of the privileged extras (friction over its limit mu P_max).
    """
    sc = cfg.scenario if sc is None else sc
    mu = sc.damper.friction_coefficient
    lo, hi = cfg.frequency_band
    # the load range the config can produce maps to [-1, 1] (default: 2 P / max_load - 1)
    p_lo, p_hi = load_range(sc)
    scale = {
        "relative_displacement": 1 / PLATFORM_REF,
        "relative_velocity": 1 / (PLATFORM_REF * OMEGA_REF),
        "tip_dynamic_left": 1 / TIP_REF,
        "tip_dynamic_right": 1 / TIP_REF,
        "radial_load": 2 / (p_hi - p_lo),
        "phase_sin": 1,
        "phase_cos": 1,
        "excitation_frequency": 2 / (hi - lo),
        "normal_left": 1 / p_hi,
        "normal_right": 1 / p_hi,
        "friction_left": 1 / (mu * p_hi),
        "friction_right": 1 / (mu * p_hi),
        "status_left": 1 / 3,
        "status_right": 1 / 3,
    }
    offset = {"radial_load": -1 - 2 * p_lo / (p_hi - p_lo), "excitation_frequency": -(hi + lo) / (hi - lo)}
    fields = OBS_FIELDS + (PRIVILEGED_FIELDS if cfg.privileged else ())
    idx = np.array([getattr(MEAS, f) for f in fields], dtype=np.int64)
    scales = np.array([scale[f] for f in fields], float)
    offsets = np.array([offset.get(f, 0) for f in fields], float)
    if sc.brake is not None:  # the load entry observes the brake's achieved clamp force, [0, F_b,max]
        idx[OBS_LOAD] = MEAS.clamp_force
        scales[OBS_LOAD] = 2.0 / sc.brake.max_clamp
        offsets[OBS_LOAD] = -1.0
    return idx, scales, offsets


def split_infos(batch: dict, n: int) -> list[dict]:
    """Per-env dicts of a batched info dict (1-D arrays to floats, rows to arrays; nested dicts too)."""
    if n == 1:  # the single envs' path, every step: the same split, without the per-env lists
        return [{k: split_infos(v, 1)[0] if isinstance(v, dict) else v.item() if v.ndim == 1 else v[0]
                 for k, v in batch.items()}]
    keys, cols = list(batch), []
    for val in batch.values():
        if isinstance(val, dict):
            cols.append(split_infos(val, n))
        elif val.ndim == 1:
            cols.append(val.tolist())
        else:
            cols.append(list(val))  # row views of a fresh array
    return [dict(zip(keys, row)) for row in zip(*cols)]


def step_rewards(amp_sq_left, amp_sq_right, action, last_action, effort_weight: float, weight=None):
    """(reward, vibration term, effort term) of the 1 ms env (``SemiActiveDamperEnv``, Rewards)
    from the step's squared tip amplitudes: one formula for floats (one env) and arrays (a
    batch), the same operations in the same order either way."""
    vib = (amp_sq_left + amp_sq_right) * (-0.5 / TIP_REF**2)  # A_L^2 + A_R^2
    if weight is not None:
        vib = vib * weight
    if effort_weight == 0.0:
        return vib, vib, (0.0 if isinstance(vib, float) else np.zeros(vib.shape[0]))
    eff = -effort_weight * (action - last_action) ** 2
    return vib + eff, vib, eff


def _column_of(m: np.ndarray):
    """one(j): a copy of column j of the batch's measurements ``m``."""
    return lambda j: m[:, j].copy()


def _columns_of(m: np.ndarray):
    """two(pair): a copy of the columns ``pair`` (a slice) of ``m``."""
    return lambda pair: m[:, pair].copy()


def _statics(model: DamperModel) -> np.ndarray:
    """(tip0_L, tip0_R, dtip_L/dP, dtip_R/dP, rel0, drel/dP): the static tips and platform gap
    under the base load and their change per newton of actuator load (``core.measure``)."""
    s0 = state.initial_state(model, 0.0, 1)[0]
    s1 = state.initial_state(model, 1000.0, 1)[0]
    tl, tr = model.tip_dofs
    wl, _, wr, _ = model.platform_dofs
    return np.array([
        s0[tl], s0[tr], (s1[tl] - s0[tl]) / 1000.0, (s1[tr] - s0[tr]) / 1000.0,
        s0[wl] - s0[wr], ((s1[wl] - s1[wr]) - (s0[wl] - s0[wr])) / 1000.0,
    ])


class _RowPhysics:
    """What a context changes in an env: its model (cached by value in ``build_model``), its
    centrifugal load, statics and observation map."""

    __slots__ = ("model", "f_c", "statics", "obs_map")
    _cache: dict = {}

    @classmethod
    def of(cls, cfg: EnvConfig, ctx: dict) -> _RowPhysics:
        sc = matrix_scenario(cfg.scenario, ctx)
        key = (sc, cfg.substep, cfg.privileged)
        row = cls._cache.get(key)
        if row is None:
            if len(cls._cache) >= 64:
                cls._cache.pop(next(iter(cls._cache)))
            row = cls._cache[key] = cls()
            row.model = build_model(sc, cfg.substep)
            row.f_c = float(row.model.const_force[row.model.radial_dof])
            row.statics = _statics(row.model)
            row.obs_map = _obs_map(cfg, sc)
        return row


#: settled starts already marched (``_settled_start``), at most ``_SETTLED_SIZE``, oldest dropped
_SETTLED: dict = {}
_SETTLED_SIZE = 4096


def _settled_start(model: DamperModel, state0: np.ndarray, exc: np.ndarray, n: int, tip_mean: np.ndarray,
                   mean_rate: float):
    """(state, tip_mean) after the passive warm-up of ``n`` substeps from ``state0``: a pure
    function of its inputs, so each one is marched once per process and then copied. The
    evaluation starts every design at the same frequencies and phases from the same settled
    states, and this saves it one warm-up per design and frequency; the states are bit for
    bit those of a march (the key holds every input's bytes and the model itself)."""
    key = (id(model), n, float(mean_rate), state0.tobytes(), exc.tobytes(), tip_mean.tobytes())
    hit = _SETTLED.get(key)
    if hit is not None and hit[0]() is model:
        return hit[1].copy(), hit[2].copy()
    row = state0[None].copy()
    tm = tip_mean[None].copy()
    core.advance(model, row, 0.0, exc[None].copy(), n, tip_mean=tm, mean_rate=mean_rate)
    if len(_SETTLED) >= _SETTLED_SIZE:
        del _SETTLED[next(iter(_SETTLED))]
    # the model is held weakly: a strong reference kept every context's step matrices (3.6 MB
    # each at 6 elements) alive for as long as its entry, up to _SETTLED_SIZE of them
    _SETTLED[key] = (weakref.ref(model), row[0].copy(), tm[0].copy())
    return row[0], tm[0]


class DamperSim:
    """Batched simulation state and measurement logic shared by the envs (no RNG)."""

    def __init__(self, cfg: EnvConfig, n_env: int):
        self.cfg = cfg
        self.n_env = n_env
        self.model: DamperModel = build_model(cfg.scenario, cfg.substep)
        sc = cfg.scenario
        self.f_c = float(self.model.const_force[self.model.radial_dof])  # N, outward
        # the action sets the load in both actuated modes ("dissipative" clips it in the core), and
        # the brake's clamp force with the brake
        self.brake = cfg.actuation == "brake"
        self.max_load = sc.brake.max_clamp if self.brake else sc.actuator.max_load
        self.semi_active = cfg.actuation in ("semi-active", "dissipative", "brake")
        self.dissipative = cfg.actuation == "dissipative"
        if cfg.feedforward is not None:  # (N0, A cos phi, A sin phi), N
            mean, amp, phase = cfg.feedforward
            self._ff = (mean, amp * math.cos(phase), amp * math.sin(phase))
        self.states = np.zeros((n_env, self.model.layout.size))
        self.command = np.zeros(n_env)  # actuator command, N
        self.msq = np.zeros((n_env, 4))
        self.frequency = np.full(n_env, sc.excitation.frequency)
        self.exc = state.excitation_array(self.frequency, sc.excitation.amplitude, 0.0, sc.excitation.interblade_phase, n_env)
        self.last_action = np.zeros(n_env)
        # static tips / platforms under the base load and per newton of actuator load
        self.statics = _statics(self.model)
        # running mean of each absolute tip (the reward's reference), m; see TIP_MEAN_TIME
        self.tip_mean = np.zeros((n_env, 2))
        self.mean_rate = core.mean_rate_for(TIP_MEAN_TIME, self.model.substep)
        self.meas = np.zeros((n_env, len(MEAS)))
        self._obs_map = _obs_map(cfg)
        self.obs = np.zeros((n_env, self._obs_map[0].size), dtype=np.float32)
        # contexts (``contexts``): each env's context, and with contexts on, its own model,
        # centrifugal load and statics (``set_context``); None rows share the config's
        self.context = [nominal_context(sc) for _ in range(n_env)]
        # the same as arrays, (n, 4) in CONTEXT_NAMES order, set once per reset: the batched info
        # and the observed context read these instead of rebuilding them every step
        self._ctx_values = np.array([[c[k] for k in CONTEXT_NAMES] for c in self.context])
        self._ctx_scaled = (np.array([cfg.contexts.scale(c) for c in self.context], dtype=np.float32)
                            if cfg.observe_context else None)
        self._rows = None if cfg.contexts is None else [None] * n_env
        self._call = None  # the bound step of the last model stepped with all envs (``_bound_call``)
        # weight of the vibration (and stress) terms, per env (``reward_normalization``); None: 1
        self.reward_weight = None if cfg.reward_normalization is None else np.ones(n_env)
        if self._rows is not None:
            self.f_c = np.full(n_env, self.f_c)
            self.statics = np.tile(self.statics, (n_env, 1))

    # -- contexts -----------------------------------------------------------------
    def set_context(self, i: int, ctx: dict) -> None:
        """Give env ``i`` the full context ``ctx`` (validated); its next reset uses it."""
        cfg = self.cfg
        row = _RowPhysics.of(cfg, ctx)
        self._rows[i] = row
        self.context[i] = dict(ctx)
        self._ctx_values[i] = [ctx[k] for k in CONTEXT_NAMES]
        if self._ctx_scaled is not None:
            self._ctx_scaled[i] = cfg.contexts.scale(ctx)
        self.f_c[i] = row.f_c
        self.statics[i] = row.statics
        if cfg.reward_normalization == "excitation":
            self.reward_weight[i] = (cfg.scenario.excitation.amplitude / ctx["excitation_amplitude"]) ** 2

    def model_of(self, i: int) -> DamperModel:
        """The model env ``i`` runs (its context's)."""
        if self._rows is None or self._rows[i] is None:
            return self.model
        return self._rows[i].model

    def _amplitude(self, i: int) -> float:
        if self._rows is None:
            return self.cfg.scenario.excitation.amplitude
        return self.context[i]["excitation_amplitude"]

    def _groups(self):
        """(model, statics, obs_map, rows or None = all) of each set of envs sharing a model."""
        if self._rows is None:
            yield self.model, self.statics, self._obs_map, None
            return
        by = {}
        for i, r in enumerate(self._rows):
            by.setdefault(id(r.model) if r is not None else 0, []).append(i)
        for idx in by.values():
            r = self._rows[idx[0]]
            model, obs_map = (self.model, self._obs_map) if r is None else (r.model, r.obs_map)
            yield model, self.statics[idx[0]], obs_map, (None if len(idx) == self.n_env else np.array(idx))

    # -- actuation ---------------------------------------------------------------
    def command_from_action(self, action: np.ndarray) -> np.ndarray:
        """Actuator command (N) for actions in [-1, 1]: total radial load (a+1)/2 * max_load.

        With a ``feedforward`` (N0, A, phi) the total load is instead
        N0 + A cos(theta + phi) + a max_load / 2, saturated to [0, max_load], with theta the
        excitation phase of the current observation.
        """
        if not self.semi_active:
            return np.zeros(action.shape[0])
        if self.brake:  # the clamp force (a+1)/2 * F_b,max; it does not load the wedge
            return load_for_action(action, self.max_load)
        if self.cfg.feedforward is None:
            return load_for_action(action, self.max_load) - self.f_c
        mean, ac, as_ = self._ff
        cos_t, sin_t = self.obs[:, OBS_COS].astype(np.float64), self.obs[:, OBS_SIN].astype(np.float64)
        total = mean + ac * cos_t - as_ * sin_t + 0.5 * action * self.max_load
        return np.clip(total, 0.0, self.max_load) - self.f_c

    def action_for_total_load(self, total):
        """Inverse map: the constant action whose commanded total radial load is ``total`` N."""
        return action_for_load(np.asarray(total, float), self.max_load)

    def passive_action(self, row: int = 0) -> float:
        """The constant action that holds env ``row``'s own (centrifugal minus gravity) load; with
        the brake, -1: the released brake, which is the passive damper."""
        if self.brake:
            return -1.0
        return float(self.action_for_total_load(self.passive_load(row)))

    def passive_load(self, row: int = 0) -> float:
        """The damper's own radial load (centrifugal minus gravity) in env ``row``, N."""
        return float(self.f_c if self._rows is None else self.f_c[row])

    # -- reset / step -------------------------------------------------------------
    def reset_index(self, i: int, frequency: float, phase0: float, start: str):
        """Reset env ``i`` to rest (or settled under the passive load) at ``frequency`` Hz."""
        sc = self.cfg.scenario
        model = self.model_of(i)
        self.frequency[i] = frequency
        self.exc[i] = state.excitation_array(frequency, self._amplitude(i), phase0, sc.excitation.interblade_phase, 1)[0]
        self.states[i] = state.initial_state(model, 0.0, 1)[0]
        self.command[i] = 0.0
        self.msq[i] = 0.0
        statics = self.statics if self._rows is None else self.statics[i]
        self.tip_mean[i] = statics[:2]
        passive_action = self.passive_action(i) if self.cfg.feedforward is None else 0.0
        self.last_action[i] = passive_action if self.semi_active else 0.0
        if start == "settled" and self.cfg.warmup > 0:
            n = int(round(self.cfg.warmup / model.substep))
            self.states[i], self.tip_mean[i] = _settled_start(model, self.states[i], self.exc[i], n,
                                                              self.tip_mean[i], self.mean_rate)
        lay = model.layout
        # the episode's clock, energy and counters start here
        t_warm = self.states[i, lay.time]
        self.exc[i, 2] += 2 * np.pi * frequency * t_warm
        self.exc[i, 3] += 2 * np.pi * frequency * t_warm
        self.states[i, lay.time] = 0.0
        self.states[i, lay.w_ext : lay.d_fric + 2] = 0.0
        self.states[i, lay.w_act] = 0.0
        self.states[i, lay.unsettled] = 0.0
        self.states[i, lay.stored_ref] = state.stored_energy(model, self.states[i : i + 1])[0]
        if self._rows is None:
            core.measure(self.model, self.states, self.statics, self.exc, self.meas, self._obs_map, self.obs)
        else:
            self._measure_all()

    def _measure_all(self) -> None:
        for model, statics, obs_map, idx in self._groups():
            if idx is None:
                core.measure(model, self.states, statics, self.exc, self.meas, obs_map, self.obs)
            else:
                meas, obs = self.meas[idx], self.obs[idx]
                core.measure(model, self.states[idx], statics, self.exc[idx], meas, obs_map, obs)
                self.meas[idx], self.obs[idx] = meas, obs

    def step(self, actions: np.ndarray) -> np.ndarray:
        """Advance all envs one control period under ``actions`` (n,) (a float for one env); return
        the tip measures (n, 4), m^2.

        Columns: mean over the substeps of x_L^2, x_R^2, A_L^2, A_R^2 with x the absolute
        tip displacement about its running mean (``TIP_MEAN_TIME``) and the squared
        instantaneous amplitude A^2 = x^2 + (tip velocity / omega)^2.
        """
        if self.semi_active:
            self.command[:] = self.command_from_action(actions)  # in place: the bound calls hold it
        if self._rows is None:
            self._bound_call(self.model, self.statics, self._obs_map)()
            return self.msq
        for model, statics, obs_map, idx in self._groups():  # envs of one context model at a time
            if idx is None:
                self._bound_call(model, statics, obs_map)()
                continue
            sub = [np.ascontiguousarray(a[idx]) for a in (self.states, self.command, self.exc, self.msq,
                                                           self.tip_mean, self.meas, self.obs)]
            st, cmd, exc, msq, tm, meas, obs = sub
            core.step_and_measure(model, st, cmd, exc, self.cfg.substeps, msq, tm, self.mean_rate, statics, meas,
                                  obs_map, obs, self.dissipative)
            self.states[idx], self.msq[idx], self.tip_mean[idx], self.meas[idx], self.obs[idx] = st, msq, tm, meas, obs
        return self.msq

    def _bound_call(self, model: DamperModel, statics: np.ndarray, obs_map: tuple) -> core.StepCall:
        """The step of every env under ``model`` (``core.StepCall`` over this sim's arrays), bound
        once per model: the last one is kept, so a single env binds once per new context."""
        call = self._call
        if call is None or call.model is not model:
            call = self._call = core.StepCall(model, self.states, self.command, self.exc, self.cfg.substeps, self.msq,
                                              self.tip_mean, self.mean_rate, statics, self.meas, obs_map, self.obs,
                                              self.dissipative)
        return call

    def rewards(self, msq: np.ndarray, actions, row: int | None = None):
        """(reward (n,), vibration term (n,), effort term (n,)); see ``SemiActiveDamperEnv``, Rewards.
        With ``row=i``: env i's three terms as floats, ``actions`` its action (a float)."""
        w = self.reward_weight
        if row is None:
            return step_rewards(msq[:, 2], msq[:, 3], actions, self.last_action, self.cfg.effort_weight, w)
        return step_rewards(float(msq[row, 2]), float(msq[row, 3]), actions, float(self.last_action[row]),
                            self.cfg.effort_weight, None if w is None else float(w[row]))

    # -- measurements ---------------------------------------------------------------
    def total_load(self) -> np.ndarray:
        """Total radial load on the damper: centrifugal + gravity + achieved actuator load, N."""
        return self.meas[:, MEAS.radial_load].copy()

    def dynamic_tip(self) -> np.ndarray:
        """Tip displacement about the static position under the current load, m, (n, 2)."""
        return self.meas[:, MEAS.tip_dynamic].copy()

    def observation(self, row: int | None = None) -> np.ndarray:
        """Current observations (n, n_obs) float32 (a copy), or with ``row=i`` env i's (n_obs,)."""
        if row is None:
            out = self.obs
            ok = np.abs(out[:, :OBS_LOAD]).max() <= OBS_BOUND  # also catches NaN
        else:  # one env, every step: the same check on its floats, without numpy's temporaries
            out = self.obs[row].copy()
            ok = all(-OBS_BOUND <= v <= OBS_BOUND for v in out[:OBS_LOAD].tolist())
        if not ok:
            raise core.DivergenceError(
                "observation is non-finite or beyond the physical range: the simulation diverged"
            )
        if self.cfg.observe_context:
            ctx = self._ctx_scaled if row is None else self._ctx_scaled[row]
            return np.concatenate([out, ctx], axis=-1)
        return out if row is not None else out.copy()

    def observed_context(self) -> np.ndarray:
        """Each env's context scaled as in the observation (``ContextSpec.scale``), (n, 4) float32."""
        return self._ctx_scaled.copy()

    def infos(self, msq: np.ndarray | None = None, row: int | None = None, **reward_terms) -> dict:
        """The info of every env, batched on axis 0 (``split_infos`` gives one dict per env),
        or with ``row=i`` the info of env i alone (floats and (2,) arrays, no batch axis).

        ``msq``: the step's tip measures (``step``; default the last step's), ``reward_terms``:
        ``reward_vibration=...`` etc., each an array with one value per env (copied), or with
        ``row`` the env's float.
        """
        q = self.msq if msq is None else msq
        if row is None:
            m, q = self.meas, q.copy()
            command = self.command.copy() if self.brake else self.command + self.f_c
            freq = self.frequency.copy()
            one = _column_of(m)  # one(j): column j, (n,) per env
            two = _columns_of(m)  # two(pair): the pair's columns, (n, 2)
            terms = {k: np.array(v, dtype=float) for k, v in reward_terms.items()}
            ctx = {k: self._ctx_values[:, j].copy() for j, k in enumerate(CONTEXT_NAMES)}
        else:  # a value per env is a float, a pair a (2,) array (a view of the env's fresh row)
            m, q = self.meas[row].copy(), q[row].copy()
            command = float(self.command[row]) if self.brake else float(self.command[row]) + self.passive_load(row)
            freq = float(self.frequency[row])
            one = m.tolist().__getitem__
            two = m.__getitem__
            terms = {k: v if isinstance(v, float) else float(v[row]) for k, v in reward_terms.items()}
            ctx = dict(self.context[row])
        return {
            "time": one(MEAS.time),
            "tip_displacement": two(MEAS.tips),
            "tip_dynamic": two(MEAS.tip_dynamic),
            "normal_force": two(MEAS.normal),
            "friction_force": two(MEAS.friction),
            "radial_load": one(MEAS.radial_load),
            "actuator_command": command,
            "excitation_frequency": freq,
            "actuator_work": one(MEAS.energy_actuator),
            "mean_square_tip": q[..., :2],
            "tip_amplitude_sq": q[..., 2:],
            "energy": {
                "input": one(MEAS.energy_input),
                "friction": two(MEAS.energy_friction),
                "material": one(MEAS.energy_material),
                "stored": one(MEAS.energy_stored),
                **({"brake": 0.0 - one(MEAS.energy_actuator)} if self.brake else {}),
            },
            **({"brake_force": one(MEAS.brake_force), "brake_state": one(MEAS.brake_status)} if self.brake else {}),
            **terms,
            "context": ctx,
        }

    def reset_infos(self, row: int | None = None) -> dict:
        """``infos`` of envs just reset: zero tip measures and reward terms."""
        n = self.n_env
        return self.infos(np.zeros((n, 4)), row, reward_vibration=np.zeros(n), reward_effort=np.zeros(n))
