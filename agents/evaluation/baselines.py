"""The baselines: the passive sweep and the per-frequency oracles built from constant-load runs."""

from __future__ import annotations

import numpy as np

from ..controllers import ConstantLoad
from .protocol import PASSIVE_MASSES, EvalSettings, FrequencyResponse, centrifugal_load_per_kg
from .rollouts import evaluate_controller, evaluate_passive

__all__ = ["passive_sweep", "scheduled_oracle", "oracle_loads", "combine_oracle", "combine_per_frequency"]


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
