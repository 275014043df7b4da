"""The per-cycle env's ``feedforward``: a load-schedule table indexed by the excitation
frequency, on which the agent's action is a residual.

A table maps frequencies (Hz) to load schedules ``{"mean": N, "cos": [N, ...], "sin": [N, ...]}``
(``SemiActiveDamperCycleEnv``, Action Space). At each decision the env plays

    clip(table action at the nearest table frequency + clip(agent action, -1, 1), -1, 1)

so the zero action plays the table, and an agent learns a feedback correction around a
model-based feedforward. ``feedforward="lookup"`` is the committed table ``data/lookup_schedules.json``:
the ``optimal_periodic_schedule`` oracle of the nominal point at 30 frequencies off the
evaluation grid (``python -m agents.schedule_oracle --lookup``), the table that the
``optimal_schedule_table`` row of ``evaluate.py`` plays open loop.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

__all__ = ["LOOKUP_TABLE_PATH", "FEEDFORWARD_NAMES", "FeedforwardTable", "load_schedule_table", "schedule_table",
           "feedforward_table", "schedule_waveform", "clipped_schedule", "feasible_schedule"]

#: the nominal lookup table (its rows: frequency_hz, schedule_N), written by agents.schedule_oracle --lookup
LOOKUP_TABLE_PATH = Path(__file__).with_name("data") / "lookup_schedules.json"
#: the named tables that ``feedforward`` accepts
FEEDFORWARD_NAMES = {"lookup": LOOKUP_TABLE_PATH}


def load_schedule_table(path) -> dict:
    """{frequency Hz: schedule dict} of a table file (its ``rows``' ``frequency_hz`` and ``schedule_N``)."""
    data = json.loads(Path(path).read_text())
    return {float(r["frequency_hz"]): r["schedule_N"] for r in data["rows"]}


@dataclass(frozen=True, eq=False)
class FeedforwardTable:
    """A table's frequencies (Hz, ascending) and their actions (n, n_act), float64."""

    frequencies: np.ndarray
    actions: np.ndarray

    def __call__(self, frequency) -> np.ndarray:
        """The actions at the nearest table frequency of each of ``frequency`` (Hz; the lower one at a tie)."""
        f = np.atleast_1d(np.asarray(frequency, float))
        return self.actions[np.abs(f[:, None] - self.frequencies[None, :]).argmin(axis=1)]


def _check_schedule(name: str, f, sched, harmonics: int) -> None:
    if not isinstance(sched, dict) or "mean" not in sched or set(sched) - {"mean", "cos", "sin"}:
        raise ValueError(f"{name}[{f}] = {sched!r:.80} must be a dict with 'mean' and optional 'cos', 'sin' (N)")
    cos, sin = sched.get("cos", []), sched.get("sin", [])
    if max(len(cos), len(sin)) > harmonics:
        raise ValueError(f"{name}[{f}] has harmonics beyond the env's: {max(len(cos), len(sin))} terms, at most "
                         f"harmonics={harmonics}")
    if len(cos) != len(sin):
        raise ValueError(f"{name}[{f}]: 'cos' and 'sin' must have the same length; got {len(cos)} and {len(sin)}")
    for v in (sched["mean"], *cos, *sin):
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            raise ValueError(f"{name}[{f}] = {sched!r:.80}: every load must be a finite number of N")


def schedule_table(value, harmonics: int, action_for_schedule, name: str = "table") -> FeedforwardTable:
    """A table {frequency Hz: {"mean", "cos", "sin"}} (N) checked, as its ascending frequencies
    and their actions ``action_for_schedule(mean, cos, sin)``, unclipped. String keys (as YAML
    or JSON give them) are frequencies too. Errors name the table as ``name``."""
    if not isinstance(value, dict) or not value:
        raise ValueError(f"{name} must be a non-empty dict {{frequency Hz: schedule}}, got {value!r:.80}")
    rows = []
    for f, sched in value.items():
        try:
            hz = float(f)
        except (TypeError, ValueError):
            hz = math.nan
        if isinstance(f, bool) or not (math.isfinite(hz) and hz > 0):
            raise ValueError(f"{name} frequency {f!r} must be a positive finite number of Hz")
        _check_schedule(name, f, sched, harmonics)
        rows.append((hz, action_for_schedule(sched["mean"], sched.get("cos", ()), sched.get("sin", ()))))
    rows.sort(key=lambda r: r[0])
    freqs = np.array([r[0] for r in rows])
    if np.any(np.diff(freqs) == 0):
        raise ValueError(f"{name} has a repeated frequency: {freqs.tolist()}")
    return FeedforwardTable(freqs, np.array([r[1] for r in rows], float))


def feedforward_table(value, harmonics: int, action_for_schedule) -> FeedforwardTable | None:
    """``feedforward`` checked: None, a name of ``FEEDFORWARD_NAMES`` or a dict {frequency Hz:
    schedule}; the table's actions through ``action_for_schedule(mean, cos, sin)``, clipped to [-1, 1]."""
    if value is None:
        return None
    if isinstance(value, str):
        if value not in FEEDFORWARD_NAMES:
            raise ValueError(f"feedforward={value!r} must be None, one of {list(FEEDFORWARD_NAMES)} or a dict "
                             "{frequency Hz: {'mean': N, 'cos': [...], 'sin': [...]}}")
        value = load_schedule_table(FEEDFORWARD_NAMES[value])
    if not isinstance(value, dict) or not value:
        raise ValueError(f"feedforward={value!r:.80} must be None, one of {list(FEEDFORWARD_NAMES)} or a non-empty "
                         "dict {frequency Hz: {'mean': N, 'cos': [...], 'sin': [...]}}")
    table = schedule_table(value, harmonics, action_for_schedule, name="feedforward table")
    return FeedforwardTable(table.frequencies, np.clip(table.actions, -1.0, 1.0))


#: samples per cycle of ``schedule_waveform`` (a clipped waveform's Fourier coefficients by the
#: rectangle rule: its kinks make the error about 1e-8 of the amplitude at this count)
WAVEFORM_SAMPLES = 8192


def schedule_waveform(schedule: dict, samples: int = WAVEFORM_SAMPLES) -> tuple[np.ndarray, np.ndarray]:
    """(theta, load N) of ``schedule`` {"mean", "cos", "sin"} over one cycle, unclipped:
    ``mean + sum_k cos[k-1] cos k theta + sin[k-1] sin k theta`` at ``samples`` phases."""
    th = np.arange(samples) * (2.0 * np.pi / samples)
    p = np.full(samples, float(schedule["mean"]))
    for k, (c, s) in enumerate(zip(schedule.get("cos", ()), schedule.get("sin", ())), start=1):
        p += c * np.cos(k * th) + s * np.sin(k * th)
    return th, p


def clipped_schedule(schedule: dict, max_load: float, samples: int = WAVEFORM_SAMPLES) -> dict:
    """The harmonics of the load that the actuator is commanded for ``schedule``: the per-cycle
    env clips the schedule's waveform to [0, max_load], and this is the clipped waveform
    projected back on the schedule's own harmonics (its mean and its cos/sin k theta terms).

    A schedule whose waveform stays in [0, max_load] is returned unchanged. One that leaves
    the range is not: the clipped waveform's higher harmonics are lost, and the projection
    itself may leave the range again (by up to 3.3 kN for the nominal table's entries at
    22.85-23.15 Hz, whose unclipped peak is 37.6 kN); ``feasible_schedule`` iterates it."""
    max_load = float(max_load)
    if not (math.isfinite(max_load) and max_load > 0):
        raise ValueError(f"max_load={max_load!r} must be a positive finite number of N")
    th, p = schedule_waveform(schedule, samples)
    if p.min() >= 0.0 and p.max() <= max_load:
        return {"mean": float(schedule["mean"]), "cos": [float(c) for c in schedule.get("cos", ())],
                "sin": [float(s) for s in schedule.get("sin", ())]}
    p = np.clip(p, 0.0, max_load)
    n = len(schedule.get("cos", ()))
    return {"mean": float(p.mean()), "cos": [float(2.0 * np.mean(p * np.cos(k * th))) for k in range(1, n + 1)],
            "sin": [float(2.0 * np.mean(p * np.sin(k * th))) for k in range(1, n + 1)]}


def feasible_schedule(schedule: dict, max_load: float, iterations: int = 200,
                      samples: int = WAVEFORM_SAMPLES) -> dict:
    """A schedule near ``schedule`` whose waveform the actuator plays unclipped: ``clipped_schedule``
    repeated ``iterations`` times (alternating projections between the waveforms inside
    [0, max_load] and those of the schedule's harmonics, which converge to a waveform in
    both), then the harmonics shrunk about the mean by the little that puts the waveform inside
    [0, max_load] at every sample. A schedule already inside is returned unchanged.

    Why it matters: by homogeneity the response to (excitation, load) scales with both, so a
    schedule scaled by g <= 1 for a lower excitation reproduces g times the nominal response
    only if the actuator did not clip it at the nominal level (``benchmarks/lookup_contexts.py``)."""
    if isinstance(iterations, bool) or not isinstance(iterations, int) or iterations < 1:
        raise ValueError(f"iterations={iterations!r} must be an int >= 1")
    s = clipped_schedule(schedule, max_load, samples)
    for _ in range(iterations - 1):
        s = clipped_schedule(s, max_load, samples)
    p = schedule_waveform(s, samples)[1]
    m = s["mean"]
    hi, lo = p.max() - m, m - p.min()
    shrink = min(1.0, (max_load - m) / hi if hi > 0 else 1.0, m / lo if lo > 0 else 1.0)
    if shrink < 1.0:
        shrink *= 1.0 - 1e-9  # a margin for the rounding of m + shrink * hi
        s = {"mean": m, "cos": [c * shrink for c in s["cos"]], "sin": [x * shrink for x in s["sin"]]}
    return s
