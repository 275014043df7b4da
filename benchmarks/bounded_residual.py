"""Ten seeds of SAC's bounded residual on the identifying table, across the envelope.

    python train.py --algo sac --conf-file agents/hyperparams/sac_identify.yml --seeds 0-9 --total-timesteps 60000
    python benchmarks/bounded_residual.py [--models docs/results/models_identify_rs03] [--workers 2]
    python train.py --algo sac --conf-file agents/hyperparams/sac_identify.yml --seeds 0-9   # session 36's default
    python benchmarks/bounded_residual.py --models docs/results/models_envelope_identify \\
        --out benchmarks/results_identify_run.json
    python train.py --algo sac --conf-file agents/hyperparams/sac_identify_mu_k.yml --seeds 0-9   # session 37's
    python benchmarks/bounded_residual.py --models docs/results/models_envelope_identify_mu_k \\
        --out benchmarks/results_identify_mu_k_run.json [--held-out-from benchmarks/results_identify_contexts_mu_k_seed17.json]
    python train.py --algo sac --conf-file agents/hyperparams/sac_identify_dense.yml --seeds 0-9   # session 38's
    python benchmarks/bounded_residual.py --models docs/results/models_envelope_identify_dense \\
        --out benchmarks/results_identify_dense_run.json [--held-out-from benchmarks/results_identify_contexts_dense_seed17.json]
    python train.py --algo sac --seeds 0-9                            # today's default run (30k decisions)
    python benchmarks/bounded_residual.py --models docs/results/models_envelope_identify_low_mu \\
        --out benchmarks/results_default_run.json [--held-out-from benchmarks/results_identify_contexts_low_mu_seed17.json]

The first two runs are the configuration of ``agents/hyperparams/sac_identify.yml``, the default of session 36 (across the envelope,
the asymmetric critic; the committed 60k models were trained before it was the default, with the
same settings given as flags): the action a residual on the identifying table
(``feedforward="identify_lookup"``), bounded by ``residual_scale=0.03``, learned by
``ResidualMlpPolicy`` (started at the zero residual, the critic trained alone for the first 5000
gradient steps), target entropy -20 and the larger-blade reward. Its untrained networks play
the table exactly (the zero residual), so the table alone
(``benchmarks/results_identify_contexts.json``) is the untrained policy's row. The default
of session 37 is the same on ``feedforward="identify_lookup_mu_k"`` (the larger library) with
``residual_gain``, its table alone ``benchmarks/results_identify_contexts_mu_k.json``; session
38's is that on ``feedforward="identify_lookup_dense"`` (``..._dense.json``), and today's that on
``feedforward="identify_lookup_low_mu"`` (``..._low_mu.json``).

Each final model (``sac_seed*/model.zip``) is played, with its run's env_kwargs, at every context
of ``CONTEXT_GRID`` on the envelope grid and at the nominal point on ``evaluate.py``'s 48-frequency
grid (the 3 s protocol), and at the 16 held-out contexts of ``benchmarks/identify_contexts.py``
(Sobol draws inside the envelope, each against its own passive optimum found there in time).
Its training objective: the mean return on the run's 8 evaluation
episodes at the first evaluation (the actor still held: the table) and at the end. Against each context's passive optimum and the fixed design from
``docs/results/envelope/summary.json`` (and the nominal passive optimum of
``docs/results/summary.json``): the IQM over the seeds with its 95 % bootstrap CI
(``agents.evaluation.report.iqm_summary``), the per-seed values and the worst seed.
"""

from __future__ import annotations

import argparse
import json
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
ENVELOPE = ROOT / "docs" / "results" / "envelope" / "summary.json"
NOMINAL = ROOT / "docs" / "results" / "summary.json"


def identify_results(models: list[str]) -> Path:
    """The table-alone results (``benchmarks/identify_contexts.py``) of the models' identifying table."""
    import yaml
    from identify_contexts import results_path

    from damper_env.envs.feedforward import LIBRARIES

    ffs = {yaml.safe_load((Path(p).parent / "config.yml").read_text())["env_kwargs"].get("feedforward") for p in models}
    if len(ffs) != 1 or next(iter(ffs)) not in LIBRARIES:
        raise SystemExit(f"error: the models' feedforward must be one identifying table; got {sorted(map(str, ffs))}")
    return results_path(next(iter(ffs)))


def _peak(args) -> tuple[str, object, float]:
    """(model, job key, band peak m) of the model at ``ctx``, on ``evaluate.py``'s 48-frequency
    grid if ``nominal_grid``, else on the envelope grid."""
    from agents.evaluation import EvalSettings
    from agents.evaluation.contexts import context_frequency_grid
    from agents.evaluation.models import evaluate_model
    from agents.evaluation.protocol import frequency_grid

    path, key, ctx, nominal_grid = args
    f, b = frequency_grid() if nominal_grid else context_frequency_grid()
    return path, key, float(evaluate_model(path, f, b, EvalSettings(), "m", context=ctx).band_peak)


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=(__doc__ or "").strip().splitlines()[0])
    ap.add_argument("--models", default=str(ROOT / "docs" / "results" / "models_identify_rs03"))
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "results_bounded_residual.json"))
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--held-out-from", default=None,
                    help="an identify_contexts.py output whose held-out contexts to play (default: that of the models' table)")
    args = ap.parse_args(argv)
    from agents.evaluation.context_report import context_entry, earlier_default_iqm
    from agents.evaluation.contexts import CONTEXT_GRID
    from agents.evaluation.report import iqm_summary

    t0 = time.time()
    paths = sorted(str(p) for p in Path(args.models).glob("sac_seed*/model.zip"))
    if not paths:
        raise SystemExit(f"error: no sac_seed*/model.zip under --models {args.models}")
    seeds = [int(Path(p).parent.name.removeprefix("sac_seed")) for p in paths]
    summary = json.loads(ENVELOPE.read_text())
    identify_path = identify_results(paths)
    identify_all = json.loads(identify_path.read_text())
    identify, held = identify_all["contexts"], identify_all.get("held_out", [])
    held_src = str(identify_path.relative_to(ROOT))
    if args.held_out_from:
        other = json.loads(Path(args.held_out_from).read_text())
        if other.get("feedforward", "identify_lookup") != identify_all.get("feedforward", "identify_lookup"):
            raise SystemExit(f"error: --held-out-from {args.held_out_from} played feedforward="
                             f"{other.get('feedforward', 'identify_lookup')!r}; the models' table is "
                             f"{identify_all.get('feedforward', 'identify_lookup')!r}")
        held, held_src = other.get("held_out", []), args.held_out_from
    nominal_ref = {c["name"]: c for c in json.loads(NOMINAL.read_text())["controllers"]}["passive_optimum"][
        "band_peak_tip_amplitude_m"]
    nominal_ctx = next(x for x, split in CONTEXT_GRID if split == "nominal")
    jobs = [(p, -1, nominal_ctx, True) for p in paths]
    jobs += [(p, c, ctx, False) for p in paths for c, (ctx, _) in enumerate(CONTEXT_GRID)]
    jobs += [(p, ("held", j), h["context"], False) for p in paths for j, h in enumerate(held)]
    with ProcessPoolExecutor(args.workers) as ex:
        peaks = {(p, c): v for p, c, v in ex.map(_peak, jobs)}
    out = {"models": args.models, "seeds": seeds, "held_out_from": held_src, "contexts": []}
    # the training objective: the mean return of the run's 8 evaluation episodes, first while the
    # actor is held at the zero residual (the table itself) and at the end
    ev = [np.load(Path(p).parent / "evaluations.npz")["results"].mean(axis=1) for p in paths]
    out["training_return"] = {"table_per_seed": [float(e[0]) for e in ev], "final_per_seed": [float(e[-1]) for e in ev],
                              "seeds_above_the_table": int(sum(e[-1] > e[0] for e in ev))}
    nom = [100.0 * (peaks[(p, -1)] / nominal_ref - 1.0) for p in paths]
    out["nominal_48_frequency_grid"] = {"per_seed_pct": nom, **iqm_summary(nom)}
    for c, (ctx, split) in enumerate(CONTEXT_GRID):
        e = context_entry(summary["contexts"], ctx)
        v = [100.0 * (peaks[(p, c)] / e["passive_optimum_band_peak_m"] - 1.0) for p in paths]
        fx = [100.0 * (peaks[(p, c)] / e["fixed_design_band_peak_m"] - 1.0) for p in paths]
        out["contexts"].append({"context": ctx, "split": split, "per_seed_pct": v,
                                "vs_passive_optimum_pct": iqm_summary(v), "vs_fixed_design_pct": iqm_summary(fx),
                                "every_seed_beats_the_passive_optimum": bool(max(v) < 0.0),
                                "table_alone_pct": context_entry(identify, ctx)["vs_passive_optimum_pct"],
                                "earlier_default_iqm_pct": earlier_default_iqm(ROOT, ctx)})
    # the identifying table's held-out contexts (benchmarks/identify_contexts.py: Sobol draws inside
    # the envelope, each against its own passive optimum found in time over MASS_GRID)
    out["held_out_contexts"] = []
    for j, h in enumerate(held):
        ref = h["passive"]["band_peak_m"]
        v = [100.0 * (peaks[(p, ("held", j))] / ref - 1.0) for p in paths]
        out["held_out_contexts"].append({"context": h["context"], "split": "held_out", "per_seed_pct": v,
                                "vs_passive_optimum_pct": iqm_summary(v),
                                "vs_fixed_design_pct": iqm_summary(
                                    [100.0 * (peaks[(p, ("held", j))] / h["fixed_design_band_peak_m"] - 1.0) for p in paths]),
                                "every_seed_beats_the_passive_optimum": bool(max(v) < 0.0),
                                "table_alone_pct": h["vs_passive_optimum_pct"]})
    for split in ("interpolation", "extrapolation", "held_out"):
        rows = [r for r in out["contexts"] + out["held_out_contexts"] if r["split"] == split]
        if not rows:
            continue
        out[split] = {"mean_iqm_pct": float(np.mean([r["vs_passive_optimum_pct"]["iqm"] for r in rows])),
                      "largest_iqm_pct": float(max(r["vs_passive_optimum_pct"]["iqm"] for r in rows)),
                      "mean_iqm_vs_fixed_design_pct": float(np.mean([r["vs_fixed_design_pct"]["iqm"] for r in rows])),
                      "worst_seed_pct": float(max(max(r["per_seed_pct"]) for r in rows)),
                      "contexts_every_seed_beats": int(sum(r["every_seed_beats_the_passive_optimum"] for r in rows)),
                      "contexts_iqm_at_least_15_pct_below": int(sum(r["vs_passive_optimum_pct"]["iqm"] <= -15.0
                                                                    for r in rows)),
                      "table_alone_mean_pct": float(np.mean([r["table_alone_pct"] for r in rows])),
                      "n": len(rows)}
    out["wall_time_s"] = round(time.time() - t0, 1)
    Path(args.out).write_text(json.dumps(out, indent=1))
    for r in out["contexts"]:
        s = r["vs_passive_optimum_pct"]
        print(f"{r['split']:13s} {r['context']}: IQM {s['iqm']:+.1f} % [{s['ci95'][0]:+.1f}, {s['ci95'][1]:+.1f}], "
              f"worst {s['worst']:+.1f} % (table {r['table_alone_pct']:+.1f}, earlier envelope default {r['earlier_default_iqm_pct']:+.1f})")
    n = out["nominal_48_frequency_grid"]
    tr = out["training_return"]
    print(f"training return: final above the table in {tr['seeds_above_the_table']} of {len(paths)} seeds")
    print(f"nominal, 48 frequencies: IQM {n['iqm']:+.1f} % [{n['ci95'][0]:+.1f}, {n['ci95'][1]:+.1f}], worst "
          f"{n['worst']:+.1f} %; interpolation: {out['interpolation']}; wrote {args.out} in {out['wall_time_s']} s")
    return out


if __name__ == "__main__":
    main()
