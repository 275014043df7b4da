"""The agents' gap to the optimal periodic schedule, frequency by frequency (issue 23, item 1).

Reads ``docs/results/screened/frequency_response.csv`` (``python evaluate.py --models
docs/results/models/sac_seed* --workers 2 --out docs/results/screened``) and, at each
in-band frequency through the resonance (22.6-24.6 Hz), compares the larger tip of each of
the ten default seeds with the ``optimal_periodic_schedule`` oracle's, both marched in
time: the median over the seeds, the best and the worst seed, in % above the oracle. Writes
``benchmarks/results_oracle_gap.json``.

    python benchmarks/oracle_gap.py
"""

from __future__ import annotations

import csv
import json
import pathlib
import statistics

ROOT = pathlib.Path(__file__).resolve().parent.parent
CSV = ROOT / "docs" / "results" / "screened" / "frequency_response.csv"
BAND = (22.6, 24.6)


def main() -> dict:
    tips: dict[str, dict[float, float]] = {}
    with open(CSV) as fh:
        for r in csv.DictReader(fh):
            if r["in_band"] == "True":
                tips.setdefault(r["name"], {})[float(r["frequency_hz"])] = float(r["tip_amplitude_m"])
    oracle = tips["optimal_periodic_schedule"]
    seeds = sorted(n for n in tips if n.startswith("sac_seed"))
    rows = []
    for f in sorted(oracle):
        if not BAND[0] <= f <= BAND[1]:
            continue
        gaps = [100.0 * (tips[s][f] / oracle[f] - 1.0) for s in seeds]
        rows.append({"frequency_hz": f, "oracle_mm": oracle[f] * 1e3, "median_gap_pct": statistics.median(gaps),
                     "best_seed_gap_pct": min(gaps), "worst_seed_gap_pct": max(gaps)})
    worst = max(rows, key=lambda r: r["median_gap_pct"])
    out = {"source": str(CSV.relative_to(ROOT)), "seeds": seeds, "rows": rows,
           "largest_median_gap": {"frequency_hz": worst["frequency_hz"], "pct": worst["median_gap_pct"]}}
    path = pathlib.Path(__file__).with_name("results_oracle_gap.json")
    path.write_text(json.dumps(out, indent=1))
    for r in rows:
        print(f"{r['frequency_hz']:5.1f} Hz: oracle {r['oracle_mm']:.3f} mm; seeds {r['median_gap_pct']:+.1f} % "
              f"(median; {r['best_seed_gap_pct']:+.1f} to {r['worst_seed_gap_pct']:+.1f})")
    print(f"wrote {path}")
    return out


if __name__ == "__main__":
    main()
