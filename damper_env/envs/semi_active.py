"""Gymnasium env: semi-active (or passive) underplatform damper on a blade pair."""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from ..physics import core
from ..physics.model import DamperModel, build_model, pair_frequencies
from ..physics.params import GRAVITY, ScenarioParams, check_real
from .render import RenderMixin

__all__ = ["SemiActiveDamperEnv", "EnvConfig", "make_config", "TIP_REF", "PLATFORM_REF"]

#: reference tip amplitude for the reward and observation scaling, m
TIP_REF = 2.0e-3
#: reference platform relative displacement for the observation scaling, m
PLATFORM_REF = 1.0e-4
#: reference angular frequency for velocity scaling, rad/s (25 Hz)
OMEGA_REF = 2.0 * math.pi * 25.0
#: default substep of the physics core, s
SUBSTEP = 5.0e-4
#: substep of the core in ``actuation="dissipative"``, s. The clipped load runs through the
#: 0.3 ms actuator lag piece by piece, so its dynamics depend on the substep until a piece is
#: well below the lag, and converge there (``benchmarks/dissipative_convergence.py``, tuned
#: synchronous law at 23.5 Hz, 1 ms control: tip 3.591 mm at a 0.5 ms substep, 3.512 /
#: 3.520 / 3.516 / 3.515 mm at 0.25 / 0.125 / 0.0625 / 0.03125 ms; friction 175 mJ per cycle
#: at 0.5 ms, 285-289 mJ below). This mode runs at 0.125 ms, 4x the force actuator's substeps
#: (which are converged at 0.5 ms: 2.396-2.397 mm over the same substeps); with its clipping
#: search the mode is about 15x slower.
DISSIPATIVE_SUBSTEP = 1.25e-4
#: time constant of the running mean of each tip that the reward's vibration measure is
#: taken about, s (see ``SemiActiveDamperEnv``, Rewards)
TIP_MEAN_TIME = 0.2

_PHYSICS_GROUPS = ("beam", "damper", "excitation", "actuator")


@dataclasses.dataclass(frozen=True)
class EnvConfig:
    """Validated, immutable configuration shared by the single and the vector env."""

    scenario: ScenarioParams
    actuation: str
    excitation_frequency: float | None
    control_period: float
    substeps: int
    start: str
    warmup: float
    privileged: bool
    effort_weight: float
    resonance_fraction: float = 0.0
    resonance_window: tuple[float, float] | None = None
    feedforward: tuple[float, float, float] | None = None  # (mean N, amplitude N, phase rad)
    substep: float = SUBSTEP  # s, the core's step: control_period / substeps

    @property
    def frequency_band(self) -> tuple[float, float]:
        return self.scenario.band


def _apply_overrides(sc: ScenarioParams, physics: dict | None) -> ScenarioParams:
    """Apply ``{"damper": {"friction_coefficient": 0.5}, "material_loss": 1e-4, ...}``."""
    if physics is None:
        return sc
    if not isinstance(physics, dict):
        raise TypeError(f"physics must be a dict of overrides, got {type(physics).__name__}")
    top = {}
    for key, val in physics.items():
        if key in _PHYSICS_GROUPS:
            group = getattr(sc, key)
            if not isinstance(val, dict):
                raise TypeError(f"physics[{key!r}] must be a dict, got {type(val).__name__}")
            names = {f.name for f in dataclasses.fields(group)}
            for k in val:
                if k not in names:
                    raise TypeError(f"unknown physics parameter {key}.{k}; known: {sorted(names)}")
            if key == "damper" and "mass" in val:
                raise TypeError(
                    f"physics['damper']['mass']={val['mass']!r} is not an override: set the mass with damper_mass"
                )
            top[key] = dataclasses.replace(group, **val)
        elif key in ("material_loss", "band"):
            top[key] = val
        else:
            raise TypeError(
                f"unknown physics override {key!r}; known: {list(_PHYSICS_GROUPS) + ['material_loss', 'band']}"
            )
    return dataclasses.replace(sc, **top)


#: largest element count per blade (build time: see SemiActiveDamperEnv, Arguments)
MAX_ELEMENTS = 60
#: shortest control period, s: 20 kHz, 10 x finer than the substep and 6 x finer than the
#: actuator's 0.3 ms lag, beyond which a shorter period changes nothing a controller can use
MIN_CONTROL_PERIOD = 5.0e-5
#: most substeps a reset's warm-up may take (60 s at the shortest control period)
MAX_WARMUP_SUBSTEPS = 1_200_000
#: static tip deflection, as a fraction of the blade length, of the largest accepted
#: excitation (see ``max_excitation_amplitude``)
MAX_STATIC_DEFLECTION = 1.0 / 250.0


def check_bool(name: str, value) -> bool:
    """Return ``value`` as a bool if it is a Python or numpy bool; else raise ``TypeError``.

    Strings such as ``"False"`` are refused: ``bool("False")`` is True.
    """
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    raise TypeError(f"{name}={value!r} must be a bool (True or False), got {type(value).__name__}")


def max_excitation_amplitude(sc: ScenarioParams) -> float:
    """Largest accepted ``excitation_amplitude`` (N/m) for the scenario's blade.

    The uniform load q whose static tip deflection q L^4 / (8 E I) is ``MAX_STATIC_DEFLECTION``
    (L / 250) of the blade length: 2.6 kN/m by default, 22 x the default 120 N/m. At
    resonance with the damper released the tip amplitude is about 28 x the static deflection
    (material damping 1.8 %), i.e. 11 % of the blade length at this load. Beyond that the
    linear (small-deflection) beam model means nothing, and around 3e4 N/m the computed tip
    moves more than the blade length (a ``DivergenceError``).
    """
    b = sc.beam
    return MAX_STATIC_DEFLECTION * b.length * 8.0 * b.youngs_modulus * b.second_moment / b.length**4


def frequency_range(band: tuple[float, float]) -> tuple[float, float]:
    """(low, high) of the accepted excitation frequencies, Hz, as ``check_real`` bounds (low open).

    The scaled frequency obs[7] = (2 f - lo - hi) / (hi - lo) must stay within +-``FREQ_BOUND``:
    f within the band's centre +- FREQ_BOUND half-widths, and above 0 (for the default
    22-29 Hz band: (0, 200.5] Hz).
    """
    lo, hi = band
    c, w = 0.5 * (lo + hi), 0.5 * (hi - lo)
    return max(0.0, c - FREQ_BOUND * w), c + FREQ_BOUND * w


def load_range(sc: ScenarioParams) -> tuple[float, float]:
    """Range (N) of the total radial load on the damper that the config can produce.

    The actuator commands a total load in [0, max_load]; the achieved load follows through a
    first-order lag from the passive load m Omega^2 R - m g cos(gravity_angle) at reset, so it
    stays in [min(0, passive), max(max_load, passive)] (``make_config`` requires passive > 0,
    so the low end is 0). A damper heavier than max_load / (Omega^2 R) (0.6 kg by default)
    has a passive load above max_load. obs[4] maps this range to [-1, 1] (for the default
    scenario and any damper up to 0.6 kg: 2 P / max_load - 1).
    """
    passive = sc.centrifugal_load - sc.damper.mass * GRAVITY * math.cos(sc.excitation.gravity_angle)
    return min(0.0, passive), max(sc.actuator.max_load, passive)


def make_config(
    damper_mass: float = 0.2,
    excitation_frequency: float | None = None,
    excitation_amplitude: float | None = None,
    actuation: str = "semi-active",
    n_elements: int = 6,
    control_period: float = 1.0e-3,
    start: str = "settled",
    warmup: float = 2.0,
    privileged: bool = False,
    effort_weight: float = 0.0,
    resonance_fraction: float = 0.0,
    feedforward: dict | None = None,
    physics: dict | None = None,
) -> EnvConfig:
    """Validate the env arguments (see ``SemiActiveDamperEnv``) and build the config."""
    if not isinstance(actuation, str) or actuation not in ("semi-active", "dissipative", "passive"):
        raise ValueError(f"actuation={actuation!r} must be 'semi-active', 'dissipative' or 'passive'")
    if not isinstance(start, str) or start not in ("settled", "rest"):
        raise ValueError(f"start={start!r} must be 'settled' or 'rest'")
    privileged = check_bool("privileged", privileged)
    sc = _apply_overrides(ScenarioParams(), physics)
    mass = check_real("damper_mass", damper_mass, 0.0, 10.0)
    step = sc.element_step() or MAX_ELEMENTS + 1
    allowed = list(range(step, MAX_ELEMENTS + 1, step))
    if (isinstance(n_elements, (bool, np.bool_)) or not isinstance(n_elements, (int, np.integer))
            or n_elements not in allowed):
        raise ValueError(
            f"n_elements={n_elements!r} must be a multiple of {step} up to {MAX_ELEMENTS}, one of {allowed}: "
            f"the platform at {sc.damper.platform_position:g} m of the {sc.beam.length:g} m blade must sit "
            "on a mesh node"
        )
    exc = sc.excitation
    if excitation_amplitude is not None:
        if "amplitude" in ((physics or {}).get("excitation") or {}):
            raise ValueError(
                f"excitation_amplitude={excitation_amplitude!r} and physics['excitation']['amplitude'] are "
                "both given; give one"
            )
        exc = dataclasses.replace(exc, amplitude=check_real(
            "excitation_amplitude", excitation_amplitude, 0.0, max_excitation_amplitude(sc), low_open=False))
    sc = dataclasses.replace(
        sc,
        damper=dataclasses.replace(sc.damper, mass=mass),
        excitation=exc,
        n_elements=int(n_elements),
    )
    p_rest = sc.centrifugal_load - sc.damper.mass * GRAVITY * math.cos(sc.excitation.gravity_angle)
    if not p_rest > 0.0:
        raise ValueError(
            f"the passive radial load m Omega^2 R - m g cos(gravity_angle) = {p_rest:.4g} N (rotor_speed="
            f"{sc.excitation.rotor_speed!r} rad/s, gravity_angle={sc.excitation.gravity_angle!r} rad) must be > 0: "
            "the damper must be pressed against the platforms at rest; raise physics['excitation']['rotor_speed']"
        )
    # also an amplitude given through physics={"excitation": {"amplitude": ...}}
    check_real("excitation_amplitude", sc.excitation.amplitude, 0.0, max_excitation_amplitude(sc), low_open=False)
    lo, hi = sc.band
    if excitation_frequency is not None:
        excitation_frequency = check_real("excitation_frequency", excitation_frequency, *frequency_range(sc.band))
    dt = check_real("control_period", control_period, MIN_CONTROL_PERIOD, 0.02, low_open=False)
    sub = dt / SUBSTEP
    n_sub = max(1, int(round(sub)))
    if abs(n_sub * SUBSTEP - dt) > 1e-12 * max(1.0, dt) and dt > SUBSTEP:
        raise ValueError(
            f"control_period={control_period!r} must be a multiple of the {SUBSTEP} s substep "
            f"(or shorter than it, down to {MIN_CONTROL_PERIOD} s)"
        )
    warm = check_real("warmup", warmup, 0.0, 60.0, low_open=False)
    sub_len = DISSIPATIVE_SUBSTEP if actuation == "dissipative" else SUBSTEP
    n_sub = max(1, int(round(dt / sub_len)))
    n_warm = warm / min(sub_len, dt)
    if n_warm > MAX_WARMUP_SUBSTEPS:  # cannot happen within the bounds above; a guard against a hang
        raise ValueError(
            f"warmup={warmup!r} s at control_period={control_period!r} s needs {n_warm:.3g} substeps; "
            f"allowed at most {MAX_WARMUP_SUBSTEPS}"
        )
    ew = check_real("effort_weight", effort_weight, 0.0, None, low_open=False)
    rf = check_real("resonance_fraction", resonance_fraction, 0.0, 1.0, low_open=False)
    window = resonance_window(sc) if rf > 0.0 else None
    ff = _check_feedforward(feedforward, sc.actuator.max_load, actuation)
    return EnvConfig(
        scenario=sc,
        actuation=actuation,
        excitation_frequency=excitation_frequency,
        control_period=dt,
        substeps=n_sub,
        start=start,
        warmup=warm,
        privileged=privileged,
        effort_weight=ew,
        resonance_fraction=rf,
        resonance_window=window,
        feedforward=ff,
        substep=dt / n_sub,
    )


def _check_feedforward(ff, max_load: float, actuation: str):
    """Validate ``feedforward={"mean": N, "amplitude": N, "phase": rad}``; return a tuple or None."""
    if ff is None:
        return None
    keys = ("mean", "amplitude", "phase")
    if not isinstance(ff, dict) or set(ff) != set(keys):
        raise ValueError(f"feedforward={ff!r} must be None or a dict with exactly the keys {list(keys)}")
    if actuation != "semi-active":
        raise ValueError(f"feedforward={ff!r} needs actuation='semi-active', got {actuation!r}")
    mean = check_real("feedforward.mean", ff["mean"], 0.0, max_load, low_open=False)
    amp = check_real("feedforward.amplitude", ff["amplitude"], 0.0, max_load, low_open=False)
    phase = check_real("feedforward.phase", ff["phase"], -100.0, 100.0)
    return (mean, amp, phase)


#: half-width added on each side of the first-pair resonance interval, Hz
RESONANCE_MARGIN = 0.5


def resonance_window(scenario: ScenarioParams) -> tuple[float, float]:
    """Frequencies (Hz) where the first blade-pair resonance lies, for any damper load.

    A friction damper's first resonance moves between the pair's frequency with the
    damper removed (``free``, zero load) and with it stuck (``stuck``, large load), so
    its peak lies in [f_free, f_stuck], widened by ``RESONANCE_MARGIN`` on each side
    and clipped to the band. Default scenario: [22.75, 24.25] Hz.
    """
    pf = pair_frequencies(scenario, n_modes=1)
    lo, hi = scenario.band
    a = min(pf.free[0], pf.stuck[0]) - RESONANCE_MARGIN
    b = max(pf.free[0], pf.stuck[0]) + RESONANCE_MARGIN
    a, b = max(a, lo), min(b, hi)
    if not a < b:
        raise ValueError(
            f"resonance_fraction > 0 needs the first-pair resonance [{a:.3g}, {b:.3g}] Hz inside band={scenario.band}"
        )
    return float(a), float(b)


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
        self.exc = core.excitation_array(self.frequency, sc.excitation.amplitude, 0.0, sc.excitation.interblade_phase, n_env)
        self.last_action = np.zeros(n_env)
        # static tips / platforms under the base load and per newton of actuator load
        s0 = core.initial_state(self.model, 0.0, 1)[0]
        s1 = core.initial_state(self.model, 1000.0, 1)[0]
        tl, tr = self.model.tip_dofs
        wl, _, wr, _ = self.model.platform_dofs
        self.statics = np.array([
            s0[tl], s0[tr], (s1[tl] - s0[tl]) / 1000.0, (s1[tr] - s0[tr]) / 1000.0,
            s0[wl] - s0[wr], ((s1[wl] - s1[wr]) - (s0[wl] - s0[wr])) / 1000.0,
        ])
        # running mean of each absolute tip (the reward's reference), m; see TIP_MEAN_TIME
        self.tip_mean = np.zeros((n_env, 2))
        self.mean_rate = core.mean_rate_for(TIP_MEAN_TIME, self.model.substep)
        self.meas = np.zeros((n_env, len(core.MEAS_FIELDS)))
        mu = sc.damper.friction_coefficient
        # observation = meas[:, idx] * scale + offset
        lo, hi = cfg.frequency_band
        # the load range the config can produce maps to [-1, 1] (default: 2 P / max_load - 1)
        p_lo, p_hi = load_range(sc)
        idx = [0, 1, 2, 3, 4, 5, 6, 21]
        scale = [1 / PLATFORM_REF, 1 / (PLATFORM_REF * OMEGA_REF), 1 / TIP_REF, 1 / TIP_REF, 2 / (p_hi - p_lo), 1, 1,
                 2 / (hi - lo)]
        off = [0, 0, 0, 0, -1 - 2 * p_lo / (p_hi - p_lo), 0, 0, -(hi + lo) / (hi - lo)]
        if cfg.privileged:
            idx += [7, 8, 9, 10, 11, 12]
            scale += [1 / p_hi] * 2 + [1 / (mu * p_hi)] * 2 + [1 / 3] * 2
            off += [0] * 6
        self._obs_map = (np.array(idx, dtype=np.int64), np.array(scale, float), np.array(off, float))
        self.obs = np.zeros((n_env, len(idx)), dtype=np.float32)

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
            return 0.5 * (action + 1.0) * self.max_load - self.f_c
        mean, ac, as_ = self._ff
        cos_t, sin_t = self.obs[:, 6].astype(np.float64), self.obs[:, 5].astype(np.float64)
        total = mean + ac * cos_t - as_ * sin_t + 0.5 * action * self.max_load
        return np.clip(total, 0.0, self.max_load) - self.f_c

    def action_for_total_load(self, total):
        """Inverse map: the constant action whose commanded total radial load is ``total`` N."""
        return 2.0 * np.asarray(total, float) / self.max_load - 1.0

    # -- reset / step -------------------------------------------------------------
    def reset_index(self, i: int, frequency: float, phase0: float, start: str):
        """Reset env ``i`` to rest (or settled under the passive load) at ``frequency`` Hz."""
        sc = self.cfg.scenario
        self.frequency[i] = frequency
        self.exc[i] = core.excitation_array(frequency, sc.excitation.amplitude, phase0, sc.excitation.interblade_phase, 1)[0]
        self.states[i] = core.initial_state(self.model, 0.0, 1)[0]
        self.command[i] = 0.0
        self.msq[i] = 0.0
        self.tip_mean[i] = self.statics[:2]
        passive_action = self.action_for_total_load(self.f_c) if self.cfg.feedforward is None else 0.0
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
        self.states[i, lay.stored_ref] = core._stored_energy(self.model, self.states[i : i + 1])[0]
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

    # -- measurements ---------------------------------------------------------------
    def total_load(self) -> np.ndarray:
        """Total radial load on the damper: centrifugal + gravity + achieved actuator load, N."""
        return self.meas[:, 4].copy()

    def dynamic_tip(self) -> np.ndarray:
        """Tip displacement about the static position under the current load, m, (n, 2)."""
        return self.meas[:, 2:4].copy()

    def observation(self) -> np.ndarray:
        """Current observations (n, n_obs) float32 (a copy)."""
        out = self.obs
        if not (np.abs(out[:, :4]).max() <= OBS_BOUND):  # also catches NaN
            raise core.DivergenceError(
                "observation is non-finite or beyond the physical range: the simulation diverged"
            )
        return out.copy()

    def info(self, i: int, reward_terms: dict) -> dict:
        m = self.meas[i]
        return {
            "time": float(m[18]),
            "tip_displacement": m[19:21].copy(),
            "tip_dynamic": m[2:4].copy(),
            "normal_force": m[7:9].copy(),
            "friction_force": m[9:11].copy(),
            "radial_load": float(m[4]),
            "actuator_command": float(self.command[i] + self.f_c),
            "excitation_frequency": float(self.frequency[i]),
            "actuator_work": float(m[22]),
            "mean_square_tip": self.msq[i, :2].copy(),
            "tip_amplitude_sq": self.msq[i, 2:].copy(),
            "energy": {
                "input": float(m[13]),
                "friction": m[14:16].copy(),
                "material": float(m[16]),
                "stored": float(m[17]),
            },
            **reward_terms,
        }

    def rewards(self, msq: np.ndarray, actions: np.ndarray):
        """(reward (n,), vibration term (n,), effort term (n,))."""
        vib = msq[:, 2:].sum(axis=1) * (-0.5 / TIP_REF**2)
        if self.cfg.effort_weight == 0.0:
            return vib, vib, np.zeros_like(vib)
        eff = -self.cfg.effort_weight * (actions - self.last_action) ** 2
        return vib + eff, vib, eff


#: bound of the scaled vibration signals; a state beyond it is reported as a divergence
OBS_BOUND = 1.0e4
#: bound of the scaled excitation frequency (band mapped to [-1, 1])
FREQ_BOUND = 50.0


def _obs_space(privileged: bool) -> spaces.Box:
    n = 8 + (6 if privileged else 0)
    low = np.full(n, -OBS_BOUND, dtype=np.float32)
    high = np.full(n, OBS_BOUND, dtype=np.float32)
    low[4:7] = -1.0
    high[4:7] = 1.0
    low[7] = -FREQ_BOUND
    high[7] = FREQ_BOUND
    if privileged:
        # normal forces too: N = k_n p + c_n dp/dt of a face closed over a substep can end it
        # slightly below 0 (the face opens in the next one)
        low[8:] = -2.0
        high[8:] = 2.0
        low[12:] = 0.0
        high[12:] = 1.0
    return spaces.Box(low, high, dtype=np.float32)


class SemiActiveDamperEnv(RenderMixin, gym.Env):
    """Two turbine blades with a cottage-roof underplatform friction damper whose radial
    (normal) load is set by a fast actuator.

    ## Description
    Two identical cantilever Timoshenko blades (1.2 m, six elements each) are excited by
    an engine-order aerodynamic load near their first bending resonance, the right blade
    lagging the left by the inter-blade phase angle. A wedge ("cottage-roof") damper of
    mass ``damper_mass`` sits under their platforms at 0.2 m from the root, pressed
    outward by centrifugal force; each face is a unilateral contact with a Jenkins
    (spring + Coulomb slider) friction law. In ``"semi-active"`` mode a piezoelectric
    actuator sets the total radial load on the damper each control period; in
    ``"passive"`` mode the damper is loaded by its own centrifugal force only. The goal
    is to keep the blades' vibration (which drives high-cycle fatigue) low across the
    excitation band. Physics and units: ``damper_env.physics``.

    ## Action Space
    ``Box(-1, 1, (1,), float32)``: the commanded total radial load on the damper,
    ``P_cmd = (a + 1) / 2 * max_load`` N, with ``max_load`` = 23.7 kN (1.2 x the
    centrifugal load of a 0.5 kg damper at 3000 rpm), so ``a = -1`` releases the damper
    and a constant action reproduces any passive design of 0.1-0.5 kg
    (``a = 2 (m Omega^2 R - m g cos(gravity_angle)) / max_load - 1``, i.e.
    ``env.unwrapped.sim.action_for_total_load(load)``). The achieved load follows the command through
    a first-order lag of 0.3 ms (about 530 Hz bandwidth). In ``"passive"`` mode the action
    is accepted and ignored. An action is a real number (Python or numpy int/float) or a
    real int/float array with one element of any shape ((1,), (1, 1), 0-d); finite actions
    outside [-1, 1] are clipped, as the actuator saturates. A wrong size, NaN or inf raises
    ``ValueError``; strings (even ``"5"``), bools, complex numbers, dicts and other objects
    raise ``TypeError`` (a bool is not a load command).

    ``actuation="dissipative"`` takes the same action, but the achieved actuator load P
    (the load beyond the damper's own centrifugal load, outward positive) never does
    positive work on the system: P v_r <= 0 with v_r the wedge's radial velocity. The core
    enforces it within every piece of a substep (``damper_env.physics.core.advance``,
    ``dissipative``): a piece is taken with the largest admissible fraction of the command,
    and a load of the wrong sign for v_r is released to 0, so ``info["actuator_work"]``
    never increases (it is the energy the device absorbs). Hardware: a controllable brake
    in the load path between disc and wedge (a friction or magnetorheological brake on a
    radial rod) whose clamping sets the largest load it can hold and which can only resist
    the wedge's radial motion, never drive it (a piezo stack behind a one-way clutch
    qualifies only as a clamp that never extends while the clutch holds). Limits: the
    device cannot raise the load faster than the wedge's own inward motion allows (the
    contacts are stiff, so any load rise pushes the wedge outward and is clipped), it has
    to drop the load at every reversal of v_r, and here its holding force is emulated by
    the lagged load, piece by piece, which converges only for pieces well below the lag, so this mode
    runs the core at ``DISSIPATIVE_SUBSTEP`` = 0.125 ms (4x finer, about 15x slower; see ``advance``);
    ``feedforward`` needs ``"semi-active"``.

    With ``feedforward={"mean": N0, "amplitude": A, "phase": phi}`` (N, N, rad) the action
    is a correction to a load schedule locked to the engine-order phase theta (obs 5-6):
    ``P_cmd = N0 + A cos(theta + phi) + a max_load / 2``, saturated to [0, max_load]. With
    ``a = 0`` this is the synchronous-modulation law of ``agents.controllers``; a learner
    then starts from that law and learns a residual (feedforward plus feedback).

    ## Observation Space
    ``Box(low, high, (8,), float32)`` (14 with ``privileged=True``), bounds +-1e4 on the
    vibration signals, +-1 on the load and phase, +-50 on the frequency; signals a rig can
    measure:

    | idx | signal | units / scaling |
    |-----|--------|-----------------|
    | 0 | platform relative displacement w_L - w_R (about its static value) | m / 1e-4 |
    | 1 | platform relative velocity | (m/s) / (1e-4 * 2 pi 25) |
    | 2 | left blade tip displacement about its static position under the current load (tip timing) | m / 2e-3 |
    | 3 | right blade tip displacement about its static position | m / 2e-3 |
    | 4 | achieved total radial load on the damper | 2 P / P_max - 1 (see below) |
    | 5 | sin of the excitation phase (once-per-rev signal times engine order) | - |
    | 6 | cos of the excitation phase | - |
    | 7 | excitation frequency (engine order times the tacho's rotor speed) | band mapped to [-1, 1] |

    ``P_max = max(max_load, passive load m Omega^2 R - m g cos(gravity_angle))``, the
    largest load the config can produce (``load_range``): ``max_load`` for the default
    scenario and any damper up to 0.6 kg, the passive load of a heavier one (so obs 4 stays
    in [-1, 1] for every accepted ``damper_mass``).

    Privileged extras (simulator internals): normal forces L/R / P_max, friction
    forces L/R / (mu P_max), face statuses L/R / 3 (0 open, 1 stick, 2-3 slip).

    ## Rewards
    ``reward = vibration + effort`` with ``vibration = -(A_L^2 + A_R^2) / 2 / (2 mm)^2``,
    where ``A^2 = x^2 + (xdot / omega)^2`` is the squared instantaneous amplitude of a
    blade tip's vibration at the excitation frequency omega, averaged over the substeps
    of the control period. ``x`` is the *absolute* tip displacement about its running
    mean, an exponential moving average with time constant ``TIP_MEAN_TIME`` = 0.2 s
    (about 5 cycles; it starts at the static tip position and runs through the warm-up),
    so the reward sees the whole alternating motion, including the blades' response to
    a modulated load, and only the static offset of a steady load is removed.
    Estimator error on steady harmonic motion at omega: the running mean's phase lag
    makes the per-step value ripple twice per cycle by about +-1/(omega tau) (+-3.6 % at
    22 Hz), and its cycle mean has a bias of -1/(2 (omega tau)^2) in A^2 (below 0.1 %
    in the band); against the frequency-domain solution of the stuck, load-modulated
    system (``tests/envs/test_load_modulation_oracle.py``) the implied rms amplitude is
    within 0.3 % (documented tolerance 1 %). For motion at k times omega the velocity
    term weights it (1 + k^2)/2 times its mean square, so higher harmonics are penalised
    more, not less. After a step of the mean load, the static offset of the new load
    decays with 0.2 s. The passive optimum at resonance scores about -2 per step and off
    resonance well under -1. ``effort = -effort_weight * (a - a_prev)^2`` (default
    weight 0). Both terms are in ``info`` (``reward_vibration``, ``reward_effort``) and
    sum exactly to the reward.

    ## Info
    ``time`` (s), ``tip_displacement`` (absolute tips L/R, m: the measure of vibration;
    the evaluation's amplitude is half its peak-to-peak), ``tip_dynamic`` (tips about
    their static position under the *current achieved* load, m: the elastic response
    not explained by the load quasi-statically; it leaves out the load-driven motion,
    so it is an observation feature, never a vibration measure), ``normal_force`` and
    ``friction_force`` (faces L/R, N), ``radial_load`` (total, N), ``actuator_command``
    (total commanded, N), ``excitation_frequency`` (Hz), ``actuator_work`` (J since
    reset), ``mean_square_tip`` and ``tip_amplitude_sq`` (the reward's x^2 and A^2 over
    the step, m^2), ``energy`` {``input``, ``friction`` (L/R), ``material``,
    ``stored``} (J since reset), ``reward_vibration``, ``reward_effort``.

    ## Starting State
    ``start="settled"`` (default): the damper rests in its static seat and the pair is run
    for ``warmup`` s (2 s) under the passive load of its own centrifugal force, so the
    episode starts in the passive steady response; ``start="rest"`` starts from the
    static rest state. The excitation frequency is drawn uniformly from
    ``frequency_band`` (22-29 Hz) at each reset unless fixed by ``excitation_frequency``
    or by ``reset(options={"excitation_frequency": f})``. With ``resonance_fraction`` p > 0
    a share p of the draws instead comes uniformly from ``resonance_window`` (the first
    pair resonance between its damper-removed and damper-stuck frequencies, +-0.5 Hz:
    22.75-24.25 Hz by default), where the band peak of every damper lies; the initial excitation phase is
    drawn uniformly in [0, 2 pi). ``options={"start": "rest"}`` overrides the start.

    ## Episode End
    No termination: the system has no failure state. Truncation after
    ``max_episode_steps`` = 2000 control periods (2 s, 47 cycles at 23.5 Hz). Measured with
    ``benchmarks/steady_state.py`` at resonance: from the settled start under a constant
    load every cycle is within 1 % of the steady amplitude from the first cycle on; after
    a step of the load to a 0.1 or 0.35 kg equivalent the response is within 1 % of its
    new steady amplitude after 1.2 s and 0.8 s (from rest: 1.1 s), so the last 0.8 s of an
    episode are steady. A diverging simulation raises ``damper_env.physics.DivergenceError``.

    ## Arguments
    ``gymnasium.make("damper_env/SemiActiveDamper-v0", **kwargs)`` with
    ``damper_mass`` (kg, default 0.2, in (0, 10]), ``excitation_frequency`` (Hz or None =
    drawn from the band; accepted (0, 200.5] Hz for the default band, ``frequency_range``:
    the band's centre +- 50 half-widths, so that obs 7 stays within +-50),
    ``excitation_amplitude`` (N/m, default 120, at most ``max_excitation_amplitude``: the
    load whose static tip deflection is 1/250 of the blade length, 2.6 kN/m by default;
    with the damper released at resonance the tip then reaches about 11 % of the blade
    length, and beyond it the linear beam model means nothing), ``actuation``
    (``"semi-active"``, ``"dissipative"`` (see Action Space) or ``"passive"``), ``n_elements`` (per blade, default 6; a multiple
    of 6 up to 60 so that the platform at 0.2 m sits on a node), ``control_period`` (s,
    default 1e-3, in [5e-5, 0.02], a multiple of the 0.5 ms substep or shorter than it),
    ``start`` (``"settled"``/``"rest"``), ``warmup`` (s, in [0, 60]), ``privileged`` (a
    Python or numpy bool; ``"False"`` and other non-bools raise ``TypeError``),
    ``effort_weight`` (>= 0), ``resonance_fraction`` (in [0, 1], default 0),
    ``feedforward`` (None or a dict, see Action Space), ``physics`` (dict of overrides, e.g.
    ``{"damper": {"friction_coefficient": 0.5}}``, ``"band": (lo, hi)`` with 0 < lo < hi,
    ``"material_loss"`` in [0, 0.01] s; the damper mass is set by ``damper_mass`` only),
    ``render_mode`` (``"rgb_array"`` or ``"human"``). Bad values raise ``ValueError``
    naming the argument, the value and what is allowed (``TypeError`` for a non-bool
    ``privileged``); unknown arguments raise ``TypeError``. Numbers given as strings are
    refused.

    Construction builds the model's step matrices once per (scenario, substep) and
    process (16 contact combinations x 4 step levels, 144 matrix exponentials of
    8 n_elements + 11 rows), on one BLAS thread. Measured on the project's 2-core machine
    (shared, load 2-14): 0.1-0.2 s at 6 elements, 0.4-1.3 s at 12, 1-2.7 s at 18, 5 s at
    30, 17 s at 60. A ``control_period`` below the 0.5 ms substep builds for that period.

    ## Version History
    * v0: initial version.
    """

    metadata = {"render_modes": ["rgb_array", "human"], "render_fps": 30}

    def __init__(self, render_mode: str | None = None, **kwargs: Any):
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode={render_mode!r} must be one of {self.metadata['render_modes']} or None")
        self.cfg = make_config(**kwargs)
        self.render_mode = render_mode
        self.sim = DamperSim(self.cfg, 1)
        self.action_space = spaces.Box(-1.0, 1.0, shape=(1,), dtype=np.float32)
        self.observation_space = _obs_space(self.cfg.privileged)
        self.frequency_band = self.cfg.frequency_band
        self._renderer = None
        self._a = np.zeros(1)

    @property
    def model(self) -> DamperModel:
        return self.sim.model

    def passive_action(self) -> np.ndarray:
        """The constant action that holds the damper's own (centrifugal minus gravity) load."""
        return np.array([self.sim.action_for_total_load(self.sim.f_c)], dtype=np.float32)

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        freq, start = _reset_options(self.cfg, options, self.np_random)
        phase0 = float(self.np_random.uniform(0.0, 2 * np.pi))
        self.sim.reset_index(0, freq, phase0, start)
        obs = self.sim.observation()[0]
        info = self.sim.info(0, {"reward_vibration": 0.0, "reward_effort": 0.0})
        if self.render_mode == "human":
            self.render()
        return obs, info

    def step(self, action):
        self._a[0] = min(1.0, max(-1.0, _scalar_action(action)))
        sim = self.sim
        msq = sim.step(self._a)
        vib = -0.5 * (msq[0, 2] + msq[0, 3]) / TIP_REF**2
        eff = -sim.cfg.effort_weight * (self._a[0] - sim.last_action[0]) ** 2
        reward = vib + eff
        sim.last_action[0] = self._a[0]
        obs = sim.observation()[0]
        info = sim.info(0, {"reward_vibration": float(vib), "reward_effort": float(eff)})
        if self.render_mode == "human":
            self.render()
        return obs, float(reward), False, False, info



_ACTION_ALLOWED = ("a finite real number (Python or numpy int/float) or a real int/float array with "
                   "one element, any shape ((), (1,), (1, 1), ...); values outside [-1, 1] are clipped")


def _scalar_action(action) -> float:
    """The single env's action as a finite float, or ``TypeError``/``ValueError`` naming it.

    Accepted: a real number or a real (int or float dtype) array of size 1. Refused: strings,
    bools (a bool is not a load command), complex numbers, dicts, other objects, NaN and inf.
    """
    if isinstance(action, np.ndarray):
        if action.size != 1 or action.dtype.kind not in "fiu":
            if action.dtype.kind not in "fiu":
                raise TypeError(f"action={action!r} has dtype {action.dtype}; allowed: {_ACTION_ALLOWED}")
            raise ValueError(f"action={action!r} has shape {action.shape}; allowed: {_ACTION_ALLOWED}")
        a = float(action.item())
    elif isinstance(action, (float, int, np.floating, np.integer)) and not isinstance(action, (bool, np.bool_)):
        a = float(action)
    elif isinstance(action, (list, tuple)):
        return _scalar_action(np.asarray(action))
    else:
        raise TypeError(f"action={action!r} is a {type(action).__name__}; allowed: {_ACTION_ALLOWED}")
    if not math.isfinite(a):
        raise ValueError(f"action={action!r} is not finite; allowed: {_ACTION_ALLOWED}")
    return a


def _check_action(action, n: int) -> np.ndarray:
    """A batch of ``n`` actions as a clipped float64 (n,) array; errors name ``action``.

    Accepted: a real (int or float dtype) array (or nested list) of n elements, shape (n,) or
    (n, 1). Refused like the single env's: strings, bools, complex, objects, NaN and inf.
    """
    a = action if isinstance(action, np.ndarray) else np.asarray(action)
    allowed = f"a finite real int/float array of shape ({n}, 1) or ({n},), clipped to [-1, 1]"
    if a.dtype.kind not in "fiu":
        raise TypeError(f"action={action!r} has dtype {a.dtype}; allowed: {allowed}")
    if a.size != n:
        raise ValueError(f"action has shape {a.shape}; allowed: {allowed}")
    a = a.reshape(n, -1)
    if a.shape[1] != 1:
        raise ValueError(f"action has shape {np.shape(action)}; allowed: {allowed}")
    a = a[:, 0].astype(np.float64)
    if not np.all(np.isfinite(a)):
        raise ValueError(f"action={a.tolist()} is not finite (NaN or inf); allowed: {allowed}")
    return np.clip(a, -1.0, 1.0)


def draw_frequency(cfg: EnvConfig, u: float) -> float:
    """Excitation frequency (Hz) for a uniform variate ``u`` in [0, 1), by inverse CDF.

    The density is uniform over ``frequency_band``, mixed with probability
    ``resonance_fraction`` with a uniform density over ``resonance_window``.
    """
    lo, hi = cfg.frequency_band
    frac = cfg.resonance_fraction
    if u < frac:
        a, b = cfg.resonance_window
        return a + (u / frac) * (b - a)
    return lo + ((u - frac) / (1.0 - frac)) * (hi - lo)


def _reset_options(cfg: EnvConfig, options: dict | None, rng: np.random.Generator):
    if options is not None and not isinstance(options, dict):
        raise TypeError(
            f"options={options!r} must be a dict or None; known keys: ['excitation_frequency', 'start']"
        )
    options = dict(options or {})
    unknown = set(options) - {"excitation_frequency", "start"}
    if unknown:
        raise TypeError(f"unknown reset option(s) {sorted(unknown)}; known: ['excitation_frequency', 'start']")
    freq = options.get("excitation_frequency", cfg.excitation_frequency)
    # draw even when fixed so that the RNG stream does not depend on the options
    drawn = draw_frequency(cfg, float(rng.random()))
    if freq is None:
        freq = drawn
    freq = check_real("excitation_frequency", freq, *frequency_range(cfg.frequency_band))
    start = options.get("start", cfg.start)
    if not isinstance(start, str) or start not in ("settled", "rest"):
        raise ValueError(f"start={start!r} must be 'settled' or 'rest'")
    return freq, start
