"""Single-seed pilots of training across the envelope: a quick screen, not the protocol.

    python benchmarks/envelope_pilots.py --models LABEL=RUN_DIR_OR_ZIP ... [--out benchmarks/results_envelope_pilots.json]

Each model runs, as ``evaluate.py --contexts`` does (its run's env_kwargs, ``contexts``
replaced by the context's single values), at 7 contexts (the nominal point and six of
``agents.evaluation.contexts.CONTEXT_GRID``'s interpolation points) on a coarse grid of 8
frequencies, 23.0-24.4 Hz in 0.2 Hz steps (the protocol's 3 s runs, last 1 s). The reference
at each context is its passive optimum: an HBM screen of 19 masses 0.2 * 2^(k/4) kg, then the
HBM-best mass and its two neighbours run in time (the 1 ms env, passive), the best of the
three. Prints each model's band peak against that optimum (%, negative is better) per context
and writes the JSON. A screen for choosing what to train, so one seed and a coarse grid.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

CONTEXTS = [(120, 0.3, 1e8), (60, 0.3, 1e8), (180, 0.3, 1e8), (120, 0.45, 1e8), (120, 0.3, 0.6e8),
            (45, 0.5, 1.4e8), (170, 0.27, 0.7e8)]
FREQS = np.round(np.arange(23.0, 24.41, 0.2), 2)


def passive_optimum(ctx: dict, settings) -> tuple[float, float]:
    from agents.evaluation.rollouts import evaluate_passive
    from damper_env.hbm import passive_sweep

    phys = {"damper": {"friction_coefficient": ctx["friction_coefficient"],
                       "normal_stiffness": ctx["contact_stiffness"], "tangential_stiffness": ctx["contact_stiffness"]}}
    masses = 0.2 * 2.0 ** (np.arange(-12, 7) / 4)
    m = passive_sweep(masses, frequencies=FREQS, excitation_amplitude=ctx["excitation_amplitude"],
                      physics=phys).optimum.damper_mass
    inb = np.ones(FREQS.size, bool)
    peaks = {mm: evaluate_passive(mm, FREQS, inb, settings, {"contexts": ctx}).band_peak
             for mm in (m / 2 ** 0.25, m, m * 2 ** 0.25)}
    best = min(peaks, key=peaks.get)
    return float(best), float(peaks[best])


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--models", nargs="+", required=True, metavar="LABEL=PATH",
                    help="label=model .zip file or run folder, one per pilot")
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "results_envelope_pilots.json"))
    args = ap.parse_args(argv)
    import torch

    torch.set_num_threads(1)
    from agents.evaluation.models import evaluate_model, resolve_model_path
    from agents.evaluation.protocol import EvalSettings

    settings = EvalSettings()
    t0 = time.time()
    for item in args.models:
        if "=" not in item:
            raise SystemExit(f"error: --models entry {item!r} must look like LABEL=PATH")
    labels = [m.split("=", 1)[0] for m in args.models]
    paths = [resolve_model_path(Path(m.split("=", 1)[1])) for m in args.models]
    out = {"command": "python benchmarks/envelope_pilots.py --models " + " ".join(args.models),
           "frequencies_hz": FREQS.tolist(), "contexts": []}
    for a, mu, k in CONTEXTS:
        ctx = {"excitation_amplitude": float(a), "friction_coefficient": mu, "contact_stiffness": k}
        m, peak = passive_optimum(ctx, settings)
        rows = []
        for label, path in zip(labels, paths):
            fr = evaluate_model(str(path), FREQS, np.ones(FREQS.size, bool), settings, label, context=ctx)
            rows.append({"label": label, "model": str(path), "band_peak_m": fr.band_peak,
                         "vs_passive_optimum_pct": 100.0 * (fr.band_peak / peak - 1.0)})
        out["contexts"].append({"context": ctx, "passive_optimum_kg": m, "passive_optimum_band_peak_m": peak,
                                "rows": rows})
        print(f"A={a:g} N/m mu={mu:g} k={k:.2g}: passive optimum {m:.3f} kg {peak * 1e3:.3f} mm; models: "
              + ", ".join(f"{r['vs_passive_optimum_pct']:+.1f} %" for r in rows), flush=True)
    out["wall_time_s"] = round(time.time() - t0, 1)
    Path(args.out).write_text(json.dumps(out, indent=1) + "\n")


if __name__ == "__main__":
    main()
