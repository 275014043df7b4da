"""The lookup-table controller (``optimal_schedule_table``) on the evaluation grid and on a
second grid, with both interpolations.

    python benchmarks/lookup_table.py [--out benchmarks/results_lookup_table.json]   # about 1 min

The table is ``damper_env/envs/data/lookup_schedules.json`` (``python -m agents.schedule_oracle --lookup``:
the optimal_periodic_schedule oracle's search at 30 frequencies, none of them on either
grid). ``agents.policies.ScheduleTablePolicy`` plays it at the frequency each observation
reports, taking the nearest table entry (the default) or interpolating each coefficient
linearly between the two nearest.

* Evaluation grid: the 48 frequencies and start-phase seed of ``evaluate.py``, against the
  passive optimum and the optimal_periodic_schedule oracle of
  ``docs/results/screened/summary.json`` (read, not recomputed).
* Second grid: 47 frequencies, 22.02 to 28.92 Hz in 0.15 Hz steps (none on the evaluation
  grid or in the table), start-phase seed 777, against the best of the passive 0.15, 0.2 and
  0.25 kg dampers run on that grid (the optimum and its neighbours on the evaluation grid).
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

from agents.evaluation import EvalSettings, evaluate_passive
from agents.evaluation.models import evaluate_lookup_table
from agents.evaluation.protocol import frequency_grid
from agents.policies import ScheduleTablePolicy
from agents.schedule_oracle import LOOKUP_PATH, load_table

ROOT = Path(__file__).resolve().parents[1]
SCREENED = ROOT / "docs" / "results" / "screened" / "summary.json"
OTHER_GRID = np.round(np.arange(22.02, 28.95, 0.15), 3)
OTHER_SEED = 777
MASSES = (0.15, 0.2, 0.25)


def _row(fr, ref: float, oracle: float | None = None) -> dict:
    out = {"band_peak_m": fr.band_peak, "peak_frequency_hz": fr.peak_frequency,
           "vs_passive_reference_pct": 100.0 * (fr.band_peak / ref - 1.0),
           "band_peak_root_stress_pa": fr.band_peak_stress,
           "tip_amplitude_m": [float(x) for x in fr.tip_amplitude]}
    if oracle is not None:
        out["points_above_the_oracle"] = out["vs_passive_reference_pct"] - 100.0 * (oracle / ref - 1.0)
    return out


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=(__doc__ or "").strip().splitlines()[0])
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "results_lookup_table.json"))
    args = ap.parse_args(argv)
    t0 = time.time()
    table = load_table(LOOKUP_PATH)
    rows = {r["name"]: r for r in json.loads(SCREENED.read_text())["controllers"]}
    ref = rows["passive_optimum"]["band_peak_tip_amplitude_m"]
    oracle = rows["optimal_periodic_schedule"]["band_peak_tip_amplitude_m"]
    f, b = frequency_grid()
    out = {"table": LOOKUP_PATH.name, "table_frequencies_hz": sorted(table), "grids": {}}
    ev = {"frequencies_hz": [float(x) for x in f], "start_phase_seed": EvalSettings().seed,
          "passive_reference": "passive_optimum of docs/results/screened/summary.json", "passive_reference_m": ref,
          "optimal_periodic_schedule_m": oracle}
    for interp in ScheduleTablePolicy.INTERPOLATIONS:
        ev[interp] = _row(evaluate_lookup_table(table, f, b, EvalSettings(), interpolation=interp), ref, oracle)
    out["grids"]["evaluation"] = ev
    st = EvalSettings(seed=OTHER_SEED)
    ob = np.ones(OTHER_GRID.size, bool)
    passive = {m: evaluate_passive(m, OTHER_GRID, ob, st).band_peak for m in MASSES}
    m_best = min(passive, key=passive.get)
    og = {"frequencies_hz": [float(x) for x in OTHER_GRID], "start_phase_seed": OTHER_SEED,
          "passive_band_peak_m": {str(m): v for m, v in passive.items()},
          "passive_reference": f"passive {m_best:.2f} kg, the best of {list(MASSES)} kg on this grid",
          "passive_reference_m": passive[m_best]}
    for interp in ScheduleTablePolicy.INTERPOLATIONS:
        og[interp] = _row(evaluate_lookup_table(table, OTHER_GRID, ob, st, interpolation=interp), passive[m_best])
    out["grids"]["second"] = og
    out["shared_frequencies"] = sorted(set(ev["frequencies_hz"]) & set(og["frequencies_hz"]) | (
        set(out["table_frequencies_hz"]) & (set(ev["frequencies_hz"]) | set(og["frequencies_hz"]))))
    out["wall_time_s"] = round(time.time() - t0, 1)
    Path(args.out).write_text(json.dumps(out, indent=1))
    for name, g in out["grids"].items():
        print(name, {k: round(g[k]["vs_passive_reference_pct"], 2) for k in ScheduleTablePolicy.INTERPOLATIONS})
    print(f"wrote {args.out} in {out['wall_time_s']} s")
    return out


if __name__ == "__main__":
    main()
