"""The evaluation protocol: durations, the frequency grid, the passive masses, the result record.

Every design is run from a settled start (the damper's own centrifugal load, 2 s warm-up)
for ``EvalSettings.duration`` s at each frequency of ``frequency_grid``, and its steady
response is measured over the last ``EvalSettings.window`` s: the tip amplitude (half the
peak-to-peak of the *absolute* tip displacement of the larger of the two blades) and the
root bending stress amplitude. The band peak is the largest amplitude over the in-band grid.
"""

from __future__ import annotations

import dataclasses

import numpy as np

__all__ = ["EvalSettings", "FrequencyResponse", "frequency_grid", "PASSIVE_MASSES", "scenario_for",
           "centrifugal_load_per_kg"]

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
        return float(self.frequencies[self.peak_index])


def scenario_for(env_kwargs=None):
    """The validated ``ScenarioParams`` of an env built with ``env_kwargs``."""
    from damper_env.envs.semi_active import make_config

    return make_config(**(env_kwargs or {})).scenario


def centrifugal_load_per_kg(env_kwargs=None) -> float:
    """Radial (centrifugal) load per kg of damper mass, Omega^2 R, in the env's scenario, N/kg."""
    sc = scenario_for(env_kwargs)
    return float(sc.excitation.rotor_speed**2 * sc.damper.radius)
