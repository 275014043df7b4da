"""Steady-state frequency-response evaluation of dampers and controllers.

Every design is run in the same env, ``damper_env/SemiActiveDamper-v0``'s native vector
env, one sub-env per excitation frequency: passive designs with
``actuation="passive", damper_mass=m``, controllers in the default semi-active env.
Each run starts settled under the damper's own centrifugal load (2 s warm-up), runs the
controller for ``duration`` s and measures the steady response over the last ``window``
s: the tip amplitude, half the peak-to-peak of the *absolute* tip displacement
``info["tip_displacement"]`` of the larger of the two blades, and the root bending
stress amplitude, from the absolute state. Nothing is measured about a reference that
moves with the load: the blades' quasi-static response to a modulated load is real
alternating motion and counts. The band peak is the largest amplitude over the in-band
grid.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from damper_env.envs.vector import DamperVectorEnv

from .controllers import ConstantLoad, Controller

__all__ = [
    "EvalSettings",
    "FrequencyResponse",
    "frequency_grid",
    "evaluate_controller",
    "evaluate_passive",
    "passive_sweep",
    "scheduled_oracle",
    "PASSIVE_MASSES",
    "scenario_for",
    "centrifugal_load_per_kg",
    "oracle_loads",
    "combine_oracle",
    "combine_per_frequency",
]

#: passive damper masses of the sweep, kg (9 masses over the seed's 0.1-0.5 kg)
PASSIVE_MASSES = tuple(np.round(np.linspace(0.1, 0.5, 9), 3))


@dataclasses.dataclass(frozen=True)
class EvalSettings:
    """Evaluation protocol: durations in s; grid given by ``frequency_grid``."""

    duration: float = 3.0
    window: float = 1.0
    quick: bool = False
    seed: int = 12345

    @classmethod
    def quick_settings(cls):
        return cls(duration=0.6, window=0.25, quick=True)


def frequency_grid(band=(22.0, 29.0), quick: bool = False):
    """(frequencies Hz, in_band mask). 0.2 Hz steps across the band (0.1 Hz through the
    resonance at 23-24.5 Hz) plus four out-of-band points; ``quick``: 6 points."""
    lo, hi = band
    if quick:
        f = np.array([lo + 0.5, 23.5, 24.0, 25.0, 27.3, hi - 0.5])
        return f, np.ones(f.size, bool)
    f = np.unique(np.round(np.concatenate([
        np.arange(lo, hi + 1e-9, 0.2),
        np.arange(23.0, 24.5 + 1e-9, 0.1),
    ]), 3))
    extra = np.array([lo - 1.0, lo - 0.5, hi + 0.5, hi + 1.0])
    freqs = np.concatenate([f, extra])
    return freqs, np.concatenate([np.ones(f.size, bool), np.zeros(extra.size, bool)])


@dataclasses.dataclass
class FrequencyResponse:
    """Steady response of one design over the grid (SI units)."""

    name: str
    frequencies: np.ndarray  # Hz
    in_band: np.ndarray
    tip_amplitude: np.ndarray  # m, larger blade
    tip_amplitude_lr: np.ndarray  # (n, 2) m
    root_stress: np.ndarray  # Pa, amplitude, larger blade
    friction_energy_per_cycle: np.ndarray  # (n, 2) J per cycle, left / right face
    friction_force_amplitude: np.ndarray  # (n, 2) N, largest |T| over the window
    actuator_work_per_cycle: np.ndarray  # (n,) J per cycle done by the actuator's load on the system
    mean_radial_load: np.ndarray  # N
    params: dict = dataclasses.field(default_factory=dict)

    @property
    def band_peak(self) -> float:
        return float(self.tip_amplitude[self.in_band].max())

    @property
    def band_peak_stress(self) -> float:
        return float(self.root_stress[self.in_band].max())

    @property
    def peak_index(self) -> int:
        return int(np.argmax(np.where(self.in_band, self.tip_amplitude, -np.inf)))

    @property
    def peak_frequency(self) -> float:
        i = np.argmax(np.where(self.in_band, self.tip_amplitude, -np.inf))
        return float(self.frequencies[i])


def scenario_for(env_kwargs=None):
    """The validated ``ScenarioParams`` of an env built with ``env_kwargs``."""
    from damper_env.envs.semi_active import make_config

    return make_config(**(env_kwargs or {})).scenario


def centrifugal_load_per_kg(env_kwargs=None) -> float:
    """Radial (centrifugal) load per kg of damper mass, Omega^2 R, in the env's scenario, N/kg."""
    sc = scenario_for(env_kwargs)
    return float(sc.excitation.rotor_speed**2 * sc.damper.radius)


def _root_stress_coefficients(venv: DamperVectorEnv):
    """Root bending stress per (w1, psi1) of each blade: sigma = M c / I (Pa per m, rad).

    A thin wrapper of ``damper_env.envs.per_cycle.root_stress_coefficients``."""
    from damper_env.envs.per_cycle import root_stress_coefficients

    return root_stress_coefficients(venv.model.scenario)


def run_frequency_response(venv: DamperVectorEnv, freqs, policy, settings: EvalSettings, name: str,
                           in_band=None, params=None, record: int | None = None):
    """Run ``policy(obs) -> actions`` (or None for passive) at each frequency of ``freqs``.

    ``venv`` must have ``num_envs == len(freqs)`` and ``max_episode_steps=None``.
    With ``record`` = index, also returns the time history of that sub-env over the window.
    """
    n = len(freqs)
    venv.reset(seed=settings.seed)
    for i, f in enumerate(freqs):
        venv.reset_index(i, options={"excitation_frequency": float(f)})
    obs = venv.sim.observation()
    if policy is not None and hasattr(policy, "bind"):
        policy.bind(venv.sim)
    if policy is not None and hasattr(policy, "reset"):
        policy.reset(n)
    dt = venv.cfg.control_period
    n_steps = int(round(settings.duration / dt))
    n_win = int(round(settings.window / dt))
    coef = _root_stress_coefficients(venv)
    ne = venv.model.scenario.n_elements
    lo = np.full((n, 2), np.inf)
    hi = np.full((n, 2), -np.inf)
    slo = np.full((n, 2), np.inf)
    shi = np.full((n, 2), -np.inf)
    load_sum = np.zeros(n)
    tmax = np.zeros((n, 2))
    hist = []
    e0 = None
    zeros = np.zeros((n, 1))
    for k in range(n_steps):
        act = zeros if policy is None else np.asarray(policy(obs), float).reshape(n, 1)
        obs, _, _, _, info = venv.step(act)
        if k == n_steps - n_win:
            e0 = info["energy"]["friction"].copy()
            w0 = info["actuator_work"].copy()
        if k >= n_steps - n_win:
            tip = info["tip_displacement"]  # absolute, m
            lo = np.minimum(lo, tip)
            hi = np.maximum(hi, tip)
            st = venv.sim.states
            sig = np.stack([st[:, 0] * coef[0] + st[:, 1] * coef[1],
                            st[:, 2 * ne] * coef[0] + st[:, 2 * ne + 1] * coef[1]], axis=1)
            slo = np.minimum(slo, sig)
            shi = np.maximum(shi, sig)
            load_sum += info["radial_load"]
            tmax = np.maximum(tmax, np.abs(info["friction_force"]))
            if record is not None:
                hist.append({
                    "time": float(info["time"][record]),
                    "tip": info["tip_displacement"][record].copy(),
                    "command": float(info["actuator_command"][record]),
                    "radial_load": float(info["radial_load"][record]),
                    "normal": info["normal_force"][record].copy(),
                    "friction": info["friction_force"][record].copy(),
                    "slip": _tangential_gaps(venv, record),
                })
    amp_lr = 0.5 * (hi - lo)
    stress = 0.5 * (shi - slo)
    cycles = settings.window * np.asarray(freqs)
    fr = FrequencyResponse(
        name=name,
        frequencies=np.asarray(freqs, float),
        in_band=np.ones(n, bool) if in_band is None else np.asarray(in_band),
        tip_amplitude=amp_lr.max(1),
        tip_amplitude_lr=amp_lr,
        root_stress=stress.max(1),
        friction_energy_per_cycle=(info["energy"]["friction"] - e0) / cycles[:, None],
        friction_force_amplitude=tmax,
        actuator_work_per_cycle=(info["actuator_work"] - w0) / cycles,
        mean_radial_load=load_sum / n_win,
        params=params or {},
    )
    return (fr, hist) if record is not None else fr


def _tangential_gaps(venv, i):
    st = venv.sim.states[i]
    n = venv.model.n_dof
    g = venv.model.gap_matrix @ st[:n]
    return np.array([g[1], g[3]])


def evaluate_controller(ctrl: Controller, freqs, in_band, settings: EvalSettings, env_kwargs=None,
                        record=None):
    """Steady frequency response of a controller in the default semi-active env."""
    venv = DamperVectorEnv(len(freqs), max_episode_steps=None, **(env_kwargs or {}))
    return run_frequency_response(venv, freqs, ctrl, settings, ctrl.name, in_band, ctrl.params(), record)


def evaluate_passive(mass: float, freqs, in_band, settings: EvalSettings, env_kwargs=None, record=None):
    """Steady frequency response of the passive damper of ``mass`` kg (no actuator)."""
    kw = dict(env_kwargs or {})
    kw.update(actuation="passive", damper_mass=float(mass))
    venv = DamperVectorEnv(len(freqs), max_episode_steps=None, **kw)
    return run_frequency_response(venv, freqs, None, settings, f"passive_{mass:.2f}kg", in_band,
                                  {"damper_mass_kg": float(mass)}, record)


def passive_sweep(freqs, in_band, settings: EvalSettings, masses=PASSIVE_MASSES, env_kwargs=None,
                  progress=None):
    """Frequency responses of all passive masses and the optimum (lowest band peak)."""
    out = []
    for m in masses:
        out.append(evaluate_passive(m, freqs, in_band, settings, env_kwargs))
        if progress is not None:
            progress()
    best = min(out, key=lambda r: r.band_peak)
    return out, best


def scheduled_oracle(freqs, in_band, settings: EvalSettings, loads=None, env_kwargs=None, progress=None):
    """Best constant load chosen separately at each frequency (an upper bound for slow schedules).

    It schedules the actuator's constant total radial load, not the damper mass: the
    wedge keeps the inertia of the env's ``damper_mass`` (0.2 kg by default), so a constant
    load equal to another mass's centrifugal load is not that passive design (at 0.3 kg
    and 24 Hz they differ by about 10 %).

    ``loads``: candidate constant total radial loads, N (default: the centrifugal loads of
    0.05-0.6 kg dampers at the scenario's rotor speed and radius, 23 values).
    """
    if loads is None:
        loads = oracle_loads(env_kwargs)
    runs = []
    for L in loads:
        runs.append(evaluate_controller(ConstantLoad(float(L)), freqs, in_band, settings, env_kwargs))
        if progress is not None:
            progress()
    return combine_oracle(runs, loads, freqs, in_band), runs


def oracle_loads(env_kwargs=None):
    """The scheduled oracle's candidate constant loads, N: the centrifugal loads of 0.05-0.6 kg."""
    return np.linspace(0.05, 0.6, 23) * centrifugal_load_per_kg(env_kwargs)


def combine_oracle(runs, loads, freqs, in_band) -> FrequencyResponse:
    """The scheduled oracle from the constant-load runs ``runs`` (one per load of ``loads``)."""
    fr, best = combine_per_frequency(runs, freqs, in_band, "scheduled_oracle")
    fr.mean_radial_load = np.asarray(loads)[best]
    fr.params = {"best_load_N": np.asarray(loads)[best].tolist()}
    return fr


def combine_per_frequency(runs, freqs, in_band, name: str, candidates=None):
    """An oracle that picks, at each frequency, the run of ``runs`` with the smallest tip
    amplitude: (FrequencyResponse, index of the chosen run per frequency). With
    ``candidates`` (the parameters of each run), ``params`` lists the chosen ones."""
    amps = np.array([r.tip_amplitude for r in runs])
    best = np.argmin(amps, axis=0)
    pick = lambda attr: np.array([getattr(runs[j], attr)[i] for i, j in enumerate(best)])  # noqa: E731
    fr = FrequencyResponse(
        name=name,
        frequencies=np.asarray(freqs, float),
        in_band=np.asarray(in_band),
        tip_amplitude=pick("tip_amplitude"),
        tip_amplitude_lr=pick("tip_amplitude_lr"),
        root_stress=pick("root_stress"),
        friction_energy_per_cycle=pick("friction_energy_per_cycle"),
        friction_force_amplitude=pick("friction_force_amplitude"),
        actuator_work_per_cycle=pick("actuator_work_per_cycle"),
        mean_radial_load=pick("mean_radial_load"),
        params={} if candidates is None else {"oracle": True,
                                              "best_params_per_frequency": [candidates[j] for j in best]},
    )
    return fr, best
