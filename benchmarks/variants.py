"""Band peak of trained runs grouped by training variant (the ablations of the README).

    python benchmarks/variants.py NAME=GLOB [NAME=GLOB ...] [--out benchmarks/results_variants.json]

Each GLOB matches run folders written by ``train.py``. Every run's final model and its
best checkpoint are evaluated with the protocol of ``evaluate.py`` (the same 44
frequencies, 3 s runs, last second measured, each in the env configuration the run was
trained with), against the passive optimum of the same sweep. Prints one line per
model and a mean and standard deviation per variant.
"""

from __future__ import annotations

import argparse
import glob
import json
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import evaluate  # noqa: E402
from agents.controllers import PolicyController  # noqa: E402
from agents.evaluation import EvalSettings, evaluate_controller, frequency_grid, passive_sweep  # noqa: E402


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("variants", nargs="+", metavar="NAME=GLOB")
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "results_variants.json"))
    args = ap.parse_args(argv)

    import torch

    torch.set_num_threads(1)
    t0 = time.time()
    freqs, in_band = frequency_grid()
    settings = EvalSettings()
    _, best = passive_sweep(freqs, in_band, settings)
    ref = best.band_peak
    print(f"passive optimum: {best.params['damper_mass_kg']} kg, band peak {ref * 1e3:.3f} mm")
    out = {"passive_optimum_band_peak_m": ref, "variants": {}}
    for item in args.variants:
        if "=" not in item:
            raise SystemExit(f"error: variant {item!r} must look like NAME=GLOB")
        name, pattern = item.split("=", 1)
        runs = sorted(glob.glob(pattern))
        if not runs:
            raise SystemExit(f"error: variant {name}: no run folder matches {pattern!r}")
        rows = []
        for run in runs:
            for which in ("model.zip", "best_model/best_model.zip"):
                model, algo, cfg = evaluate.load_model(Path(run) / which)
                fr = evaluate_controller(PolicyController(model, name), freqs, in_band, settings,
                                         cfg.get("env_kwargs") or {})
                pct = 100.0 * (fr.band_peak / ref - 1.0)
                rows.append({"run": run, "model": which, "seed": cfg.get("seed"),
                             "band_peak_tip_amplitude_m": fr.band_peak, "peak_frequency_hz": fr.peak_frequency,
                             "vs_passive_optimum_pct": pct, "env_kwargs": cfg.get("env_kwargs")})
                print(f"{name:12s} seed {cfg.get('seed')} {which:26s} {fr.band_peak * 1e3:.3f} mm at "
                      f"{fr.peak_frequency:.1f} Hz  {pct:+.1f} %", flush=True)
        summary = {}
        for which in ("model.zip", "best_model/best_model.zip"):
            p = np.array([r["vs_passive_optimum_pct"] for r in rows if r["model"] == which])
            summary[which] = {"mean_pct": float(p.mean()), "std_pct": float(p.std(ddof=1)) if p.size > 1 else 0.0,
                              "per_seed_pct": p.tolist()}
            print(f"{name:12s} {which:26s} mean {p.mean():+.1f} % +- {summary[which]['std_pct']:.1f}")
        out["variants"][name] = {"glob": pattern, "models": rows, "summary": summary}
    out["wall_time_s"] = round(time.time() - t0, 1)
    Path(args.out).write_text(json.dumps(out, indent=1))
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
