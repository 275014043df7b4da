"""Band peak of trained runs grouped by training variant (the ablations of the README).

    python benchmarks/variants.py NAME=GLOB [NAME=GLOB ...] [--out benchmarks/results_variants.json]

Each GLOB matches run folders written by ``train.py`` (quote it, so that the shell does not
expand it). Only folders holding ``model.zip`` or ``best_model/best_model.zip`` count as
runs: anything else the glob matches, such as the ``seeds_summary_*.json`` that
``train.py --seeds`` writes beside the run folders, is skipped and listed. Every run's
final model and its best checkpoint (where present) are evaluated with the protocol of
``evaluate.py`` (the same 48 frequencies, 44 of them in the band, 3 s runs, last second
measured, each in the env configuration the run was trained with), against the passive
optimum of the same sweep. Prints one line per model and, per variant, the IQM with its
bootstrap CI and the worst seed; the JSON also records the command line and the wall time.
"""

from __future__ import annotations

import argparse
import glob
import json
import shlex
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import evaluate  # noqa: E402
from agents.evaluation import EvalSettings, frequency_grid, passive_sweep  # noqa: E402
from agents.model_eval import check_model_file, evaluate_model, physics_identity, physics_kwargs  # noqa: E402

#: what makes a folder a run: its final model, its best checkpoint, or both
MODEL_FILES = ("model.zip", "best_model/best_model.zip")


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
        matches = sorted(glob.glob(pattern))
        runs = [m for m in matches if any((Path(m) / f).is_file() for f in MODEL_FILES)]
        skipped = [m for m in matches if m not in runs]
        if skipped:
            print(f"{name}: skipped {len(skipped)} match(es) of {pattern!r} without {' or '.join(MODEL_FILES)}: "
                  + ", ".join(skipped))
        if not runs:
            raise SystemExit(f"error: variant {name}: no run folder with a model matches {pattern!r}"
                             + (f" (matched only {', '.join(skipped)})" if skipped else ""))
        plan.append((name, pattern, runs))
    # one physics for all variants and their passive optimum (as evaluate.py requires)
    kws = {}
    for _, _, runs in plan:
        for r in runs:
            model = next(Path(r) / f for f in MODEL_FILES if (Path(r) / f).is_file())
            kw = physics_kwargs(check_model_file(model).get("env_kwargs") or {})
            kws[physics_identity(kw)] = kw
    if len(kws) > 1:
        raise SystemExit(f"error: the variants were trained in different physics: {list(kws.values())}")
    physics = next(iter(kws.values()))
    _, best = passive_sweep(freqs, in_band, settings, env_kwargs=physics)
    ref = best.band_peak
    ref_stress = best.band_peak_stress
    print(f"passive optimum: {best.params['damper_mass_kg']} kg, band peak {ref * 1e3:.3f} mm")
    out = {"command": "python benchmarks/variants.py " + shlex.join(argv if argv is not None else sys.argv[1:]),
           "passive_optimum_band_peak_m": ref, "env_kwargs": physics, "variants": {}}
    for name, pattern, runs in plan:
        rows = []
        for run in runs:
            for which in MODEL_FILES:
                if not (Path(run) / which).is_file():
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
        for which in MODEL_FILES:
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
