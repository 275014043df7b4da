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
           "feedforward_table"]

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
