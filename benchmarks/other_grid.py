"""The default run's ten final models on a frequency grid of their own.

    python benchmarks/other_grid.py [--out benchmarks/results_other_grid.json]
    python benchmarks/other_grid.py --models "docs/results/models_brake/sac_seed*" \
        --summary docs/results/brake/summary.json --out benchmarks/results_other_grid_brake.json

What it runs: every ``docs/results/models/sac_seed*/model.zip`` (or the run folders of
``--models``, each in the physics and actuation of its ``config.yml``) on 47 frequencies, 22.05 to
28.95 Hz in 0.15 Hz steps (offset by 0.05 Hz from the evaluation grid, so no frequency is
shared with it), with another start-phase seed (``EvalSettings(seed=777)``; the evaluation
uses 12345), 3 s runs measured over the last second as in ``evaluate.py``. The reference
is recomputed on that grid, but only from the passive dampers of 0.15, 0.2 and 0.25 kg
(the optimum and its neighbours on the evaluation grid), not from the full 0.1-0.5 kg
sweep; each model's band peak is given against the best of the three. For comparison the
file also holds each seed's figure on the evaluation grid, read from
``docs/results/summary.json`` (or ``--summary``; not recomputed). Prints one line and writes the JSON.
"""

from __future__ import annotations

import argparse
import glob
import json
import sys
import time
from pathlib import Path

import numpy as np
import torch

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import evaluate  # noqa: E402
from agents.evaluation import EvalSettings, evaluate_passive  # noqa: E402
from agents.model_eval import evaluate_model  # noqa: E402

MODELS = "docs/results/models/sac_seed*"
MASSES = (0.15, 0.2, 0.25)
SEED = 777


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "results_other_grid.json"),
                    help="where to write the JSON (default: %(default)s)")
    ap.add_argument("--models", default=MODELS, help="glob of run folders named sac_seedN (default: %(default)s)")
    ap.add_argument("--summary", default="docs/results/summary.json",
                    help="the evaluate.py summary.json of those models on the evaluation grid (default: %(default)s)")
    args = ap.parse_args(argv)
    t0 = time.time()
    torch.set_num_threads(1)
    f = np.round(np.arange(22.05, 29.0, 0.15), 3)
    b = np.ones(f.size, bool)
    st = EvalSettings(seed=SEED)
    passive = {m: evaluate_passive(m, f, b, st).band_peak for m in MASSES}
    best_mass = min(passive, key=passive.get)
    ref = passive[best_mass]
    evaluation = {c["name"]: c["vs_passive_optimum_pct"]
                  for c in json.loads((ROOT / args.summary).read_text())["controllers"]}
    seeds, other, on_eval, peaks, models = [], [], [], [], []
    runs = sorted(glob.glob(str(ROOT / args.models)), key=lambda d: int(d.rsplit("sac_seed", 1)[1]))
    if not runs:
        raise SystemExit(f"error: --models {args.models!r} matches no run folder")
    for d in runs:
        seed = int(d.rsplit("sac_seed", 1)[1])
        fr = evaluate_model(d + "/model.zip", f, b, st, "x")
        seeds.append(seed)
        models.append(str(Path(d, "model.zip").relative_to(ROOT)))
        peaks.append(fr.band_peak)
        other.append(100 * (fr.band_peak / ref - 1))
        on_eval.append(evaluation[f"sac_seed{seed}"])
    s_other, s_eval = evaluate.iqm_summary(other), evaluate.iqm_summary(on_eval)
    diff = [a - e for a, e in zip(other, on_eval)]
    out = {
        "what": "a run's final models on another grid, against the best of the passive dampers in "
                f"passive_band_peak_m re-run on that grid; evaluation_grid_pct is read from {args.summary}",
        "frequencies_hz": f.tolist(),
        "start_phase_seed": SEED,
        "duration_s": st.duration,
        "window_s": st.window,
        "passive_band_peak_m": {f"{m:.2f}": v for m, v in passive.items()},
        "passive_reference_mass_kg": best_mass,
        "passive_reference_band_peak_m": ref,
        "models": models,
        "seeds": seeds,
        "band_peak_tip_amplitude_m": peaks,
        "other_grid_pct": other,
        "other_grid_iqm_pct": s_other["iqm"],
        "other_grid_ci95_pct": s_other["ci95"],
        "other_grid_worst_pct": s_other["worst"],
        "evaluation_grid_pct": on_eval,
        "evaluation_grid_iqm_pct": s_eval["iqm"],
        "max_abs_difference_points": max(abs(x) for x in diff),
        "wall_time_s": round(time.time() - t0, 1),
    }
    Path(args.out).write_text(json.dumps(out, indent=1))
    print(f"grid {f[0]}-{f[-1]} Hz, {f.size} frequencies; passive reference {best_mass} kg, {ref * 1e3:.3f} mm; "
          f"per seed {[round(x, 1) for x in other]}, IQM {s_other['iqm']:.1f} %, worst {s_other['worst']:.1f} %; "
          f"largest change from the evaluation grid {out['max_abs_difference_points']:.1f} points; "
          f"{out['wall_time_s']} s; wrote {args.out}")


if __name__ == "__main__":
    main()
