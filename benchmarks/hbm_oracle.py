"""The optimal periodic schedule (an oracle) at a few frequencies, by HBM, verified in time.

For each frequency: the schedule (mean, 1x, 2x) of ``damper_env.hbm.oracle.
optimal_periodic_schedule``, its HBM and time-marched (settled start, 3 s, last 1 s) tip
amplitude of the larger blade, against the passive 0.2 kg damper and the tuned synchronous
law marched the same way. Writes ``benchmarks/results_hbm_oracle.json``.

    python benchmarks/hbm_oracle.py
"""

from __future__ import annotations

import json
import math
import pathlib
import time

from damper_env.hbm.oracle import optimal_periodic_schedule
from damper_env.hbm.verify import time_response

A, PHI, N0 = 7895.683520871488, 0.5235987755982988, 15791.367041742977
TUNED = {"mean": N0, "cos": [A * math.cos(PHI)], "sin": [-A * math.sin(PHI)]}
FREQS = (22.6, 23.3, 23.6, 24.0, 25.0, 27.3)


def main(out_path=None):
    rows = []
    t0 = time.perf_counter()
    for f in FREQS:
        r = optimal_periodic_schedule(f)
        passive = float(time_response(f)["tip_amplitude"].max())
        tuned = float(time_response(f, schedule=TUNED)["tip_amplitude"].max())
        row = {"frequency_hz": f, "schedule_N": r.schedule, "hbm_mm": float(r.hbm_tip_amplitude.max() * 1e3), "hbm_objective_mm": r.hbm_objective * 1e3,
               "time_mm": r.time_max_tip_amplitude * 1e3,
               "hbm_vs_time_pct": 100 * (r.hbm_tip_amplitude.max() / r.time_max_tip_amplitude - 1),
               "passive_time_mm": passive * 1e3, "tuned_law_time_mm": tuned * 1e3,
               "vs_passive_pct": 100 * (r.time_max_tip_amplitude / passive - 1),
               "vs_tuned_law_pct": 100 * (r.time_max_tip_amplitude / tuned - 1),
               "actuator_work_per_cycle_J": r.actuator_work_per_cycle, "hbm_evaluations": r.evaluations,
               "wall_time_s": round(r.wall_time_s, 1),
               "starts": [{"start": s, "end": e, "hbm_mm": v * 1e3} for s, e, v in r.starts]}
        rows.append(row)
        print(f"{f} Hz: oracle {row['time_mm']:.4f} mm in time (HBM {row['hbm_mm']:.4f}, worst over the family {row['hbm_objective_mm']:.4f}, "
              f"{row['hbm_vs_time_pct']:+.2f} %), passive {row['passive_time_mm']:.4f}, tuned law "
              f"{row['tuned_law_time_mm']:.4f}; {r.evaluations} HBM solves, {r.wall_time_s:.1f} s", flush=True)
    out = {"rows": rows, "wall_time_s": round(time.perf_counter() - t0, 1)}
    path = pathlib.Path(out_path) if out_path else pathlib.Path(__file__).with_name("results_hbm_oracle.json")
    path.write_text(json.dumps(out, indent=1))
    print(f"wrote {path}")


if __name__ == "__main__":
    import argparse

    ap = argparse.ArgumentParser(description=(__doc__ or "").strip().splitlines()[0])
    ap.add_argument("--out", default=None, help="where to write the results (default: benchmarks/results_hbm_oracle.json)")
    main(ap.parse_args().out)
