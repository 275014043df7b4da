"""``evaluate.py`` with the HBM pre-screen against the evaluation it replaces.

Runs ``python evaluate.py --models docs/results/models/sac_seed* --workers 2 --no-plots``
(every baseline, the per-frequency oracles screened by HBM, the optimal_periodic_schedule
row, the ten committed default models and their untrained starts) and compares every row
it shares with ``docs/results/summary.json``, whose per-frequency oracles marched every
candidate in time: the band peak, the root stress at the peak and the in-band mean square,
and, for the scheduled synchronous oracle, the frequencies at which the screen chose
another candidate than the exhaustive march. Writes ``benchmarks/results_evaluate_screen.json``.

    python benchmarks/evaluate_screen.py          # about 3 min on 2 cores
    python benchmarks/evaluate_screen.py --repeat 3 --timing-models ...   # the README figure: the median of 3

The reference also holds three 1 ms models (final, best checkpoint, untrained), which are
not committed; ``--timing-models`` adds stand-ins of the same size (1 ms SAC runs of a
few hundred steps), so that the wall time covers every row of the reference.
"""

from __future__ import annotations

import argparse
import glob
import json
import pathlib
import subprocess
import sys
import tempfile
import time

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parent.parent
REFERENCE = ROOT / "docs" / "results" / "summary.json"
KEYS = ("band_peak_tip_amplitude_m", "band_peak_root_stress_pa", "band_rms_tip_amplitude_m")


def compare(new: dict, ref: dict) -> dict:
    """Per shared row, the relative change (%) of each of ``KEYS``."""
    old = {r["name"]: r for r in ref["controllers"]}
    rows = {}
    for r in new["controllers"]:
        o = old.get(r["name"])
        if o is None:
            continue
        rows[r["name"]] = {k: 100.0 * (r[k] / o[k] - 1.0) for k in KEYS if r.get(k) and o.get(k)}
    return rows


def chosen_candidates(summary: dict) -> list | None:
    row = next((r for r in summary["controllers"] if r["name"] == "scheduled_synchronous"), None)
    return None if row is None else row.get("params", {}).get("best_params_per_frequency")


def _numbers(summary: dict) -> str:
    return json.dumps({k: v for k, v in summary.items() if k not in ("wall_time_s", "task_wall_time_s")},
                      sort_keys=True)


def main(out_path=None, workers: int = 2, timing_models=(), repeat: int = 1) -> dict:
    models = sorted(glob.glob(str(ROOT / "docs" / "results" / "models" / "sac_seed*")))
    models += list(timing_models)
    runs = []
    for _ in range(repeat):
        with tempfile.TemporaryDirectory() as tmp:
            cmd = [sys.executable, str(ROOT / "evaluate.py"), "--models", *models, "--workers", str(workers),
                   "--no-plots", "--out", tmp]
            t0 = time.perf_counter()
            subprocess.run(cmd, check=True, cwd=ROOT)
            runs.append((time.perf_counter() - t0, json.loads((pathlib.Path(tmp) / "summary.json").read_text())))
    new = runs[0][1]
    if any(_numbers(s) != _numbers(new) for _, s in runs[1:]):
        raise SystemExit("the repeated evaluations differ in their numbers")
    walls = sorted(w for w, _ in runs)
    wall = walls[len(walls) // 2]
    ref = json.loads(REFERENCE.read_text())
    diffs = compare(new, ref)
    if timing_models:  # stand-ins for the reference's 1 ms models: timed, not compared
        diffs = {n: d for n, d in diffs.items() if "_1ms" not in n}
    freqs = new["settings"]["frequencies_hz"]
    a, b = chosen_candidates(new), chosen_candidates(ref)
    other = [f for f, x, y in zip(freqs, a or [], b or []) if x != y]
    worst = {k: max(((abs(d[k]), n) for n, d in diffs.items() if k in d), default=(0.0, None)) for k in KEYS}
    out = {"command": " ".join(["python evaluate.py --models docs/results/models/sac_seed*", *timing_models,
                                "--workers", str(workers), "--no-plots"]),
           "timing_models": list(timing_models),
           "wall_time_s": round(wall, 1),
           "summary_wall_time_s": float(np.median([s["wall_time_s"] for _, s in runs])),
           "repeats": {"wall_time_s": [round(w, 1) for w, _ in runs],
                       "summary_wall_time_s": [s["wall_time_s"] for _, s in runs],
                       "task_time_s": [round(sum(s["task_wall_time_s"].values()), 1) for _, s in runs],
                       "numbers_equal": True},
           "reference": str(REFERENCE.relative_to(ROOT)), "reference_wall_time_s": ref.get("wall_time_s"),
           "rows_compared": len(diffs), "largest_change_pct": {k: {"pct": v, "row": n} for k, (v, n) in worst.items()},
           "scheduled_synchronous_other_candidate_hz": other, "per_row_pct": diffs,
           "new_rows": [r["name"] for r in new["controllers"] if r["name"] not in {x["name"] for x in ref["controllers"]}],
           "rows_not_reproduced": [r["name"] for r in ref["controllers"]
                                   if r["name"] not in {x["name"] for x in new["controllers"]}]}
    path = pathlib.Path(out_path) if out_path else pathlib.Path(__file__).with_name("results_evaluate_screen.json")
    path.write_text(json.dumps(out, indent=1))
    print(json.dumps({k: v for k, v in out.items() if k != "per_row_pct"}, indent=1))
    print(f"wrote {path}")
    return out


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=(__doc__ or "").strip().splitlines()[0])
    ap.add_argument("--out", default=None, help="default: benchmarks/results_evaluate_screen.json")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--timing-models", nargs="*", default=[], metavar="ZIP",
                    help="more models, evaluated for the wall time only (their rows are not compared): e.g. "
                         "stand-ins for the reference's 1 ms models, which are not committed")
    ap.add_argument("--repeat", type=int, default=1,
                    help="run evaluate.py this many times and report the median times (the numbers must agree)")
    args = ap.parse_args()
    if args.repeat < 1:
        ap.error(f"--repeat {args.repeat}: must be at least 1")
    main(args.out, args.workers, args.timing_models, args.repeat)
