"""The steady window's bookkeeping, shared by every runner (``agents.evaluation.rollouts``).

A runner feeds the samples that fall in the window (``add``) and the energy ledger at the
window's two ends (``mark_start``, ``mark_end``); ``response`` turns them into a
:class:`~agents.evaluation.protocol.FrequencyResponse`: half the peak-to-peak of the
absolute tips and of the root stress (the larger blade), the largest |friction force|, the
mean radial load, and the friction energy and actuator work per cycle.
"""

from __future__ import annotations

import numpy as np

from .protocol import FrequencyResponse

__all__ = ["SteadyWindow"]


class SteadyWindow:
    """Extremes, sums and the energy ledger of ``n`` runs (one per frequency) over the window."""

    def __init__(self, n: int):
        self.n = n
        self.tip_lo = np.full((n, 2), np.inf)
        self.tip_hi = np.full((n, 2), -np.inf)
        self.stress_lo = np.full((n, 2), np.inf)
        self.stress_hi = np.full((n, 2), -np.inf)
        self.load_sum = np.zeros(n)
        self.load_count = np.zeros(n)
        self.friction_max = np.zeros((n, 2))
        self.friction_energy = [np.zeros((n, 2)), np.zeros((n, 2))]  # at the start, at the end
        self.actuator_work = [np.zeros(n), np.zeros(n)]
        self.time = [np.zeros(n), np.zeros(n)]

    def add(self, rows, tip, stress, radial_load, friction) -> None:
        """Samples of the runs ``rows`` (an index or a slice), stacked along axis 0: ``tip``,
        ``stress`` and ``friction`` (m, ..., 2), ``radial_load`` (m, ...)."""
        self.tip_lo[rows] = np.minimum(self.tip_lo[rows], tip.min(0))
        self.tip_hi[rows] = np.maximum(self.tip_hi[rows], tip.max(0))
        self.stress_lo[rows] = np.minimum(self.stress_lo[rows], stress.min(0))
        self.stress_hi[rows] = np.maximum(self.stress_hi[rows], stress.max(0))
        self.load_sum[rows] += radial_load.sum(0)
        self.load_count[rows] += radial_load.shape[0]
        self.friction_max[rows] = np.maximum(self.friction_max[rows], np.abs(friction).max(0))

    def _mark(self, end: int, rows, friction_energy, actuator_work, time) -> None:
        self.friction_energy[end][rows] = friction_energy
        self.actuator_work[end][rows] = actuator_work
        self.time[end][rows] = time

    def mark_start(self, rows, friction_energy, actuator_work, time=0.0) -> None:
        """The energy ledger (friction energy (.., 2), actuator work, J; time, s) where the window opens."""
        self._mark(0, rows, friction_energy, actuator_work, time)

    def mark_end(self, rows, friction_energy, actuator_work, time=0.0) -> None:
        """The energy ledger where the window closes."""
        self._mark(1, rows, friction_energy, actuator_work, time)

    def elapsed(self) -> np.ndarray:
        """Time between the two ends of the energy ledger, s, per run."""
        return self.time[1] - self.time[0]

    def response(self, name: str, freqs, in_band, cycles, params=None) -> FrequencyResponse:
        """The steady response; ``cycles``: excitation cycles per run between the ledger's ends."""
        n = self.n
        amp_lr = 0.5 * (self.tip_hi - self.tip_lo)
        stress = 0.5 * (self.stress_hi - self.stress_lo)
        cycles = np.asarray(cycles)
        return FrequencyResponse(
            name=name,
            frequencies=np.asarray(freqs, float),
            in_band=np.ones(n, bool) if in_band is None else np.asarray(in_band),
            tip_amplitude=amp_lr.max(1),
            tip_amplitude_lr=amp_lr,
            root_stress=stress.max(1),
            friction_energy_per_cycle=(self.friction_energy[1] - self.friction_energy[0]) / cycles[:, None],
            friction_force_amplitude=self.friction_max,
            actuator_work_per_cycle=(self.actuator_work[1] - self.actuator_work[0]) / cycles,
            mean_radial_load=self.load_sum / np.maximum(self.load_count, 1),
            params=params or {},
        )
