"""Band peak of trained runs grouped by training variant (the ablations of the README).

    python benchmarks/variants.py NAME=GLOB [NAME=GLOB ...] [--out benchmarks/results_variants.json]

Each GLOB matches run folders written by ``train.py``. Every run's final model and its
best checkpoint are evaluated with the protocol of ``evaluate.py`` (the same 44
frequencies, 3 s runs, last second measured, each in the env configuration the run was
trained with), against the passive optimum of the same sweep. Prints one line per
model and, per variant, the IQM with its bootstrap CI and the worst seed.
"""

from __future__ import annotations

import argparse
import glob
import json
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import evaluate  # noqa: E402
from agents.evaluation import EvalSettings, frequency_grid, passive_sweep  # noqa: E402
from agents.model_eval import check_model_file, evaluate_model, physics_identity, physics_kwargs  # noqa: E402


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("variants", nargs="+", metavar="NAME=GLOB")
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "results_variants.json"),
                    help="where to write the JSON (default: %(default)s)")
    args = ap.parse_args(argv)

    t0 = time.time()
    freqs, in_band = frequency_grid()
    settings = EvalSettings()
    plan = []
    for item in args.variants:
        if "=" not in item:
            raise SystemExit(f"error: variant {item!r} must look like NAME=GLOB")
        name, pattern = item.split("=", 1)
        runs = sorted(glob.glob(pattern))
        if not runs:
            raise SystemExit(f"error: variant {name}: no run folder matches {pattern!r}")
        plan.append((name, pattern, runs))
    # one physics for all variants and their passive optimum (as evaluate.py requires)
    kws = {physics_identity(physics_kwargs(check_model_file(Path(r) / "model.zip").get("env_kwargs") or {})):
           physics_kwargs(check_model_file(Path(r) / "model.zip").get("env_kwargs") or {})
           for _, _, runs in plan for r in runs}
    if len(kws) > 1:
        raise SystemExit(f"error: the variants were trained in different physics: {list(kws.values())}")
    physics = next(iter(kws.values()))
    _, best = passive_sweep(freqs, in_band, settings, env_kwargs=physics)
    ref = best.band_peak
    ref_stress = best.band_peak_stress
    print(f"passive optimum: {best.params['damper_mass_kg']} kg, band peak {ref * 1e3:.3f} mm")
    out = {"passive_optimum_band_peak_m": ref, "env_kwargs": physics, "variants": {}}
    for name, pattern, runs in plan:
        rows = []
        for run in runs:
            for which in ("model.zip", "best_model/best_model.zip"):
                if not (Path(run) / which).exists():
                    continue
                fr = evaluate_model(str(Path(run) / which), freqs, in_band, settings, name)
                pct = 100.0 * (fr.band_peak / ref - 1.0)
                spct = 100.0 * (fr.band_peak_stress / ref_stress - 1.0)
                rows.append({"run": run, "model": which, "seed": fr.params.get("seed"),
                             "band_peak_tip_amplitude_m": fr.band_peak, "peak_frequency_hz": fr.peak_frequency,
                             "vs_passive_optimum_pct": pct, "band_peak_root_stress_pa": fr.band_peak_stress,
                             "root_stress_vs_passive_optimum_pct": spct})
                print(f"{name:12s} seed {fr.params.get('seed')} {which:26s} {fr.band_peak * 1e3:.3f} mm at "
                      f"{fr.peak_frequency:.1f} Hz  {pct:+.1f} %; root stress {fr.band_peak_stress / 1e6:.1f} MPa "
                      f"({spct:+.1f} %)", flush=True)
        summary = {}
        for which in ("model.zip", "best_model/best_model.zip"):
            p = [r["vs_passive_optimum_pct"] for r in rows if r["model"] == which]
            sp = [r["root_stress_vs_passive_optimum_pct"] for r in rows if r["model"] == which]
            if p:
                summary[which] = evaluate.iqm_summary(p) | {"per_seed_pct": p}
                summary[which]["root_stress"] = evaluate.iqm_summary(sp) | {"per_seed_pct": sp}
                lo, hi = summary[which]["ci95"]
                slo, shi = summary[which]["root_stress"]["ci95"]
                print(f"{name:12s} {which:26s} IQM {summary[which]['iqm']:+.1f} % [{lo:+.1f}, {hi:+.1f}], worst "
                      f"{summary[which]['worst']:+.1f} %; root stress IQM {summary[which]['root_stress']['iqm']:+.1f} % "
                      f"[{slo:+.1f}, {shi:+.1f}]")
        out["variants"][name] = {"glob": pattern, "models": rows, "summary": summary}
    out["wall_time_s"] = round(time.time() - t0, 1)
    Path(args.out).write_text(json.dumps(out, indent=1))
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
