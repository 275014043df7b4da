"""Passive design by HBM: the sweep of damper masses and the passive optimum, in seconds.

The evaluation's protocol (``agents.evaluation``): each design's *band peak* is the largest
tip amplitude of the larger blade over the in-band frequencies of the evaluation grid,
and the passive optimum is the mass with the lowest band peak among the 9 masses of
0.1-0.5 kg. Here every response is an HBM ``frequency_response`` instead of a 5 s time
march per frequency. ``refine=True`` also minimises the band peak over the continuous
mass in [0.1, 0.5] kg (bounded Brent search).
"""

from __future__ import annotations

import dataclasses
import time

import numpy as np

from .solver import PeriodicSolution, frequency_response

__all__ = ["PASSIVE_MASSES", "evaluation_grid", "DesignPoint", "SweepResult", "passive_sweep"]

#: the evaluation's passive masses, kg (``agents.evaluation.PASSIVE_MASSES``)
PASSIVE_MASSES = tuple(np.round(np.linspace(0.1, 0.5, 9), 3))


def evaluation_grid(band=(22.0, 29.0)):
    """(frequencies Hz, in_band mask): ``agents.evaluation.frequency_grid`` (tested equal),
    written here so that ``damper_env`` does not import ``agents``."""
    lo, hi = band
    f = np.unique(np.round(np.concatenate([np.arange(lo, hi + 1e-9, 0.2), np.arange(23.0, 24.5 + 1e-9, 0.1)]), 3))
    extra = np.array([lo - 1.0, lo - 0.5, hi + 0.5, hi + 1.0])
    return np.concatenate([f, extra]), np.concatenate([np.ones(f.size, bool), np.zeros(extra.size, bool)])


@dataclasses.dataclass(frozen=True)
class DesignPoint:
    """One passive design's response over the grid (SI units)."""

    damper_mass: float
    frequencies: np.ndarray
    in_band: np.ndarray
    solutions: list

    @property
    def tip_amplitude(self) -> np.ndarray:
        """Larger blade's tip amplitude at each frequency, m."""
        return np.array([s.max_tip_amplitude for s in self.solutions])

    @property
    def peak_index(self) -> int:
        return int(np.argmax(np.where(self.in_band, self.tip_amplitude, -np.inf)))

    @property
    def band_peak(self) -> float:
        return float(self.tip_amplitude[self.peak_index])

    @property
    def peak_frequency(self) -> float:
        return float(self.frequencies[self.peak_index])

    @property
    def peak_solution(self) -> PeriodicSolution:
        return self.solutions[self.peak_index]


@dataclasses.dataclass(frozen=True)
class SweepResult:
    designs: list
    optimum: DesignPoint
    refined_mass: float | None
    refined_band_peak: float | None
    wall_time_s: float


def _design(mass, freqs, in_band, **kw) -> DesignPoint:
    return DesignPoint(float(mass), freqs, in_band, frequency_response(freqs, damper_mass=float(mass), **kw))


def passive_sweep(masses=PASSIVE_MASSES, *, frequencies=None, in_band=None, refine=False, **kw) -> SweepResult:
    """Band peak of each passive mass and the optimum; ``kw`` as ``frequency_response``'s
    (``excitation_amplitude``, ``physics``, ``harmonics``, ``samples``)."""
    t0 = time.perf_counter()
    if frequencies is None:
        frequencies, in_band = evaluation_grid()
    freqs = np.asarray(frequencies, float)
    in_band = np.ones(freqs.size, bool) if in_band is None else np.asarray(in_band, bool)
    designs = [_design(m, freqs, in_band, **kw) for m in masses]
    best = min(designs, key=lambda d: d.band_peak)
    m_ref = a_ref = None
    if refine:
        import scipy.optimize

        res = scipy.optimize.minimize_scalar(lambda m: _design(m, freqs, in_band, **kw).band_peak,
                                             bounds=(min(masses), max(masses)), method="bounded",
                                             options={"xatol": 2e-3})
        m_ref, a_ref = float(res.x), float(res.fun)
    return SweepResult(designs, best, m_ref, a_ref, time.perf_counter() - t0)
