"""The batched simulation under every env: ``DamperSim``, the 1 ms observation, the reward and the info."""

from __future__ import annotations

import math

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


def obs_space(privileged: bool) -> spaces.Box:
    """The 1 ms observation space (``SemiActiveDamperEnv``, Observation Space)."""
    n_obs = len(OBS_FIELDS)
    n = n_obs + (len(PRIVILEGED_FIELDS) if privileged else 0)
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


def _obs_map(cfg: EnvConfig) -> tuple:
    """(measurement columns, scales, offsets) of the observation: obs = meas[:, idx] * scale + offset."""
    sc = cfg.scenario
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
    return (np.array([getattr(MEAS, f) for f in fields], dtype=np.int64),
            np.array([scale[f] for f in fields], float),
            np.array([offset.get(f, 0) for f in fields], float))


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


def _copy(a: np.ndarray) -> np.ndarray:
    return a.copy()


class DamperSim:
    """Batched simulation state and measurement logic shared by the envs (no RNG)."""

    def __init__(self, cfg: EnvConfig, n_env: int):
        self.cfg = cfg
        self.n_env = n_env
        self.model: DamperModel = build_model(cfg.scenario, cfg.substep)
        sc = cfg.scenario
        self.f_c = float(self.model.const_force[self.model.radial_dof])  # N, outward
        self.max_load = sc.actuator.max_load
        # the action sets the load in both actuated modes; "dissipative" clips it in the core
        self.semi_active = cfg.actuation in ("semi-active", "dissipative")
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
        s0 = state.initial_state(self.model, 0.0, 1)[0]
        s1 = state.initial_state(self.model, 1000.0, 1)[0]
        tl, tr = self.model.tip_dofs
        wl, _, wr, _ = self.model.platform_dofs
        self.statics = np.array([
            s0[tl], s0[tr], (s1[tl] - s0[tl]) / 1000.0, (s1[tr] - s0[tr]) / 1000.0,
            s0[wl] - s0[wr], ((s1[wl] - s1[wr]) - (s0[wl] - s0[wr])) / 1000.0,
        ])
        # running mean of each absolute tip (the reward's reference), m; see TIP_MEAN_TIME
        self.tip_mean = np.zeros((n_env, 2))
        self.mean_rate = core.mean_rate_for(TIP_MEAN_TIME, self.model.substep)
        self.meas = np.zeros((n_env, len(MEAS)))
        self._obs_map = _obs_map(cfg)
        self.obs = np.zeros((n_env, self._obs_map[0].size), dtype=np.float32)

    # -- actuation ---------------------------------------------------------------
    def command_from_action(self, action: np.ndarray) -> np.ndarray:
        """Actuator command (N) for actions in [-1, 1]: total radial load (a+1)/2 * max_load.

        With a ``feedforward`` (N0, A, phi) the total load is instead
        N0 + A cos(theta + phi) + a max_load / 2, saturated to [0, max_load], with theta the
        excitation phase of the current observation.
        """
        if not self.semi_active:
            return np.zeros(action.shape[0])
        if self.cfg.feedforward is None:
            return load_for_action(action, self.max_load) - self.f_c
        mean, ac, as_ = self._ff
        cos_t, sin_t = self.obs[:, OBS_COS].astype(np.float64), self.obs[:, OBS_SIN].astype(np.float64)
        total = mean + ac * cos_t - as_ * sin_t + 0.5 * action * self.max_load
        return np.clip(total, 0.0, self.max_load) - self.f_c

    def action_for_total_load(self, total):
        """Inverse map: the constant action whose commanded total radial load is ``total`` N."""
        return action_for_load(np.asarray(total, float), self.max_load)

    def passive_action(self) -> float:
        """The constant action that holds the damper's own (centrifugal minus gravity) load."""
        return float(self.action_for_total_load(self.f_c))

    # -- reset / step -------------------------------------------------------------
    def reset_index(self, i: int, frequency: float, phase0: float, start: str):
        """Reset env ``i`` to rest (or settled under the passive load) at ``frequency`` Hz."""
        sc = self.cfg.scenario
        self.frequency[i] = frequency
        self.exc[i] = state.excitation_array(frequency, sc.excitation.amplitude, phase0, sc.excitation.interblade_phase, 1)[0]
        self.states[i] = state.initial_state(self.model, 0.0, 1)[0]
        self.command[i] = 0.0
        self.msq[i] = 0.0
        self.tip_mean[i] = self.statics[:2]
        passive_action = self.passive_action() if self.cfg.feedforward is None else 0.0
        self.last_action[i] = passive_action if self.semi_active else 0.0
        if start == "settled" and self.cfg.warmup > 0:
            n = int(round(self.cfg.warmup / self.model.substep))
            row = self.states[i : i + 1]
            core.advance(self.model, row, 0.0, self.exc[i : i + 1], n, tip_mean=self.tip_mean[i : i + 1],
                         mean_rate=self.mean_rate)
            self.states[i] = row[0]
        lay = self.model.layout
        # the episode's clock, energy and counters start here
        t_warm = self.states[i, lay.time]
        self.exc[i, 2] += 2 * np.pi * frequency * t_warm
        self.exc[i, 3] += 2 * np.pi * frequency * t_warm
        self.states[i, lay.time] = 0.0
        self.states[i, lay.w_ext : lay.d_fric + 2] = 0.0
        self.states[i, lay.w_act] = 0.0
        self.states[i, lay.unsettled] = 0.0
        self.states[i, lay.stored_ref] = state.stored_energy(self.model, self.states[i : i + 1])[0]
        core.measure(self.model, self.states, self.statics, self.exc, self.meas, self._obs_map, self.obs)

    def step(self, actions: np.ndarray) -> np.ndarray:
        """Advance all envs one control period; return the tip measures (n, 4), m^2.

        Columns: mean over the substeps of x_L^2, x_R^2, A_L^2, A_R^2 with x the absolute
        tip displacement about its running mean (``TIP_MEAN_TIME``) and the squared
        instantaneous amplitude A^2 = x^2 + (tip velocity / omega)^2.
        """
        if self.semi_active:
            self.command = self.command_from_action(actions)
        core.step_and_measure(self.model, self.states, self.command, self.exc, self.cfg.substeps, self.msq,
                              self.tip_mean, self.mean_rate, self.statics, self.meas, self._obs_map, self.obs,
                              self.dissipative)
        return self.msq

    def rewards(self, msq: np.ndarray, actions: np.ndarray):
        """(reward (n,), vibration term (n,), effort term (n,)); see ``SemiActiveDamperEnv``, Rewards."""
        vib = msq[:, 2] + msq[:, 3]  # A_L^2 + A_R^2, bit for bit msq[:, 2:].sum(axis=1)
        vib *= -0.5 / TIP_REF**2
        if self.cfg.effort_weight == 0.0:
            return vib, vib, np.zeros(vib.shape[0])
        eff = -self.cfg.effort_weight * (actions - self.last_action) ** 2
        return vib + eff, vib, eff

    # -- measurements ---------------------------------------------------------------
    def total_load(self) -> np.ndarray:
        """Total radial load on the damper: centrifugal + gravity + achieved actuator load, N."""
        return self.meas[:, MEAS.radial_load].copy()

    def dynamic_tip(self) -> np.ndarray:
        """Tip displacement about the static position under the current load, m, (n, 2)."""
        return self.meas[:, MEAS.tip_dynamic].copy()

    def observation(self) -> np.ndarray:
        """Current observations (n, n_obs) float32 (a copy)."""
        out = self.obs
        if not (np.abs(out[:, :OBS_LOAD]).max() <= OBS_BOUND):  # also catches NaN
            raise core.DivergenceError(
                "observation is non-finite or beyond the physical range: the simulation diverged"
            )
        return out.copy()

    def infos(self, msq: np.ndarray | None = None, row: int | None = None, **reward_terms) -> dict:
        """The info of every env, batched on axis 0 (``split_infos`` gives one dict per env),
        or with ``row=i`` the info of env i alone (floats and (2,) arrays, no batch axis).

        ``msq``: the step's tip measures (``step``; default the last step's), ``reward_terms``:
        ``reward_vibration=...`` etc., each an array with one value per env (copied).
        """
        q = self.msq if msq is None else msq
        if row is None:
            m, one, cmd, freq = self.meas, _copy, self.command, self.frequency
            terms = {k: np.array(v, dtype=float) for k, v in reward_terms.items()}
        else:  # a value per env is a float, a pair a (2,) array
            m, q, one = self.meas[row], q[row], float
            cmd, freq = self.command[row], self.frequency[row]
            terms = {k: float(v[row]) for k, v in reward_terms.items()}
        mt = m.T  # mt[column]: (n,) per env, or the env's float
        return {
            "time": one(mt[MEAS.time]),
            "tip_displacement": m[..., MEAS.tips].copy(),
            "tip_dynamic": m[..., MEAS.tip_dynamic].copy(),
            "normal_force": m[..., MEAS.normal].copy(),
            "friction_force": m[..., MEAS.friction].copy(),
            "radial_load": one(mt[MEAS.radial_load]),
            "actuator_command": one(cmd + self.f_c),
            "excitation_frequency": one(freq),
            "actuator_work": one(mt[MEAS.energy_actuator]),
            "mean_square_tip": q[..., :2].copy(),
            "tip_amplitude_sq": q[..., 2:].copy(),
            "energy": {
                "input": one(mt[MEAS.energy_input]),
                "friction": m[..., MEAS.energy_friction].copy(),
                "material": one(mt[MEAS.energy_material]),
                "stored": one(mt[MEAS.energy_stored]),
            },
            **terms,
        }

    def reset_infos(self, row: int | None = None) -> dict:
        """``infos`` of envs just reset: zero tip measures and reward terms."""
        n = self.n_env
        return self.infos(np.zeros((n, 4)), row, reward_vibration=np.zeros(n), reward_effort=np.zeros(n))
