"""The identifying table across the envelope: a blind controller that infers the context.

    python benchmarks/identify_contexts.py [--feedforward identify_lookup] [--out ...] [--workers 2]

``feedforward="identify_lookup"`` (or ``--feedforward identify_lookup_mu_k``, ``identify_lookup_dense`` or ``identify_lookup_low_mu``, its larger libraries) of the per-cycle env with the zero residual
(``damper_env.envs.feedforward.ContextIdentifyingTable``): the nominal table for the first
``ID_CYCLES`` decisions, then the library's table nearest to the context that the estimator
(``python -m agents.context_estimator``) infers from those cycles, scaled to the estimated level.
It never sees the context. At each context of ``agents.evaluation.contexts.CONTEXT_GRID``, the
3 s protocol:

* on the envelope grid (``context_frequency_grid``, 20 frequencies), against each context's
  passive optimum from ``docs/results/envelope/summary.json``;
* on the same grid shifted by ``SHIFT_HZ``, off every entry of the library's tables (which sit on
  the envelope grid) and of the nominal table (on the 0.05 Hz points between), against the best of the passive optimum's mass and its two neighbours on
  ``MASS_GRID`` run on that shifted grid (1 ms env, ``actuation="passive"``);
* the estimate at every frequency (info ``context_estimate``) against the true context;
* against the envelope's best fixed passive design (``summary.json``'s ``envelope.fixed_design_kg``,
  at the grid's contexts its committed band peak, at the held-out ones run here);
* at ``--held-out`` further contexts drawn inside the envelope (scrambled Sobol, seed
  ``HELD_OUT_SEED``, none of the estimator's), on the envelope grid, against the best passive
  mass found in time there: masses of ``MASS_GRID`` around the load rule's guess
  (the nominal mass x (A / A_0)(mu_0 / mu)), walked until the best has a worse one on each side;
* beside it, from the same summary and ``benchmarks/results_lookup_contexts.json`` (not
  recomputed): the nominal table blind to the context, the SAC default's IQM.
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
LOOKUP_CONTEXTS = ROOT / "benchmarks" / "results_lookup_contexts.json"
#: the second frequency grid: the envelope grid moved by a quarter of its finest step
SHIFT_HZ = 0.025
#: the Sobol seed of the held-out contexts (the estimator's are 11 and 12)
HELD_OUT_SEED = 7
#: every held-out set drawn so far: seed 7, then 17 (after session 37's choices) and 19 (after session 38's)
HELD_OUT_SEEDS = (HELD_OUT_SEED, 17, 19)
#: the Sobol seeds of the library rules' validation contexts (library_rule.py, library_choice.py)
RULE_SEEDS = (13, 15)


def results_path(feedforward: str = "identify_lookup") -> Path:
    """This benchmark's output for the identifying table ``feedforward`` (a name of ``LIBRARIES``)."""
    tail = feedforward.removeprefix("identify_lookup")
    return ROOT / "benchmarks" / f"results_identify_contexts{tail}.json"


def _identify(ctx: dict, freqs, in_band, feedforward: str) -> dict:
    """Band peak, per-frequency tips, estimates and tables of the identifying table at ``ctx``."""
    from agents.evaluation import EvalSettings
    from agents.evaluation.rollouts import evaluate_cycle_policy
    from agents.policies import ConstantPolicy
    from damper_env.envs.cycle_vector import DamperCycleVectorEnv
    from damper_env.envs.feedforward import ESTIMATED_CONTEXT, ID_CYCLES

    kw = {"contexts": ctx, "feedforward": feedforward}
    zero = ConstantPolicy(np.zeros(5))
    fr = evaluate_cycle_policy(zero, freqs, in_band, EvalSettings(), kw)
    # the estimates: the same envs' first ID_CYCLES decisions (the evaluation's seed and start)
    n = len(freqs)
    venv = DamperCycleVectorEnv(num_envs=n, max_episode_steps=None, **kw)
    venv.reset_many([EvalSettings().seed] * n, [{"excitation_frequency": float(f)} for f in freqs])
    for _ in range(ID_CYCLES):
        *_, info = venv.step(np.zeros((n, 5)))
    est = info["context_estimate"]
    return {"band_peak_m": float(fr.band_peak), "band_peak_root_stress_pa": float(fr.band_peak_stress),
            "tip_amplitude_m": np.asarray(fr.tip_amplitude, float).tolist(),
            "estimate": {k: est[:, i].tolist() for i, k in enumerate(ESTIMATED_CONTEXT)},
            "table": info["feedforward_table"].tolist(), "gain": info["feedforward_gain"].tolist()}


def _passive_best(ctx: dict, mass: float, freqs, in_band) -> dict:
    from agents.evaluation import EvalSettings
    from agents.evaluation.contexts import MASS_GRID
    from agents.evaluation.rollouts import evaluate_passive

    k = int(np.argmin(np.abs(np.array(MASS_GRID) - mass)))
    masses = [MASS_GRID[j] for j in (k - 1, k, k + 1) if 0 <= j < len(MASS_GRID)]
    peaks = {m: float(evaluate_passive(m, freqs, in_band, EvalSettings(), {"contexts": ctx}).band_peak) for m in masses}
    best = min(peaks, key=peaks.get)
    return {"mass_kg": best, "band_peak_m": peaks[best], "band_peak_by_mass_m": {f"{m:g}": v for m, v in peaks.items()}}


def _passive_walk(ctx: dict, freqs, in_band) -> dict:
    """The best passive mass of ``MASS_GRID`` at ``ctx`` in time: from the load rule's guess, step
    toward the better neighbour until the best has a worse (or no) neighbour on each side."""
    from agents.evaluation import EvalSettings
    from agents.evaluation.contexts import MASS_GRID
    from agents.evaluation.rollouts import evaluate_passive
    from damper_env.envs.contexts import nominal_context
    from damper_env.physics.params import ScenarioParams

    sc = ScenarioParams()
    nom = nominal_context(sc)
    grid = np.array(MASS_GRID)
    guess = sc.damper.mass * (ctx["excitation_amplitude"] / nom["excitation_amplitude"]) * (
        nom["friction_coefficient"] / ctx["friction_coefficient"])
    peaks: dict[int, float] = {}

    def peak(j: int) -> float:
        if j not in peaks:
            peaks[j] = float(evaluate_passive(float(grid[j]), freqs, in_band, EvalSettings(),
                                              {"contexts": ctx}).band_peak)
        return peaks[j]

    j = int(np.argmin(np.abs(np.log(grid / guess))))
    while True:
        nb = [k for k in (j - 1, j + 1) if 0 <= k < grid.size]
        best = min(nb, key=peak)
        if peak(best) >= peak(j):
            break
        j = best
    return {"mass_kg": float(grid[j]), "band_peak_m": peaks[j],
            "band_peak_by_mass_m": {f"{grid[k]:g}": v for k, v in sorted(peaks.items())},
            "at_grid_edge": j in (0, grid.size - 1)}


def _held_out(args) -> dict:
    ctx, fixed_kg, ff = args
    from agents.evaluation.contexts import context_frequency_grid

    f, b = context_frequency_grid()
    from agents.evaluation import EvalSettings
    from agents.evaluation.rollouts import evaluate_passive

    r = {"context": ctx, "identifying": _identify(ctx, f, b, ff), "passive": _passive_walk(ctx, f, b)}
    r["fixed_design_band_peak_m"] = float(evaluate_passive(fixed_kg, f, b, EvalSettings(),
                                                           {"contexts": ctx}).band_peak)
    r["vs_passive_optimum_pct"] = 100.0 * (r["identifying"]["band_peak_m"] / r["passive"]["band_peak_m"] - 1.0)
    r["vs_fixed_design_pct"] = 100.0 * (r["identifying"]["band_peak_m"] / r["fixed_design_band_peak_m"] - 1.0)
    return r


def _context(args) -> dict:
    ctx, mass, ff = args
    from agents.evaluation.contexts import context_frequency_grid

    f, b = context_frequency_grid()
    return {"grid": _identify(ctx, f, b, ff), "shifted": _identify(ctx, f + SHIFT_HZ, b, ff),
            "shifted_passive": _passive_best(ctx, mass, f + SHIFT_HZ, b)}


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=(__doc__ or "").strip().splitlines()[0])
    from damper_env.envs.feedforward import LIBRARIES

    ap.add_argument("--feedforward", default="identify_lookup", choices=sorted(LIBRARIES),
                    help="the identifying table (its library; default: %(default)s)")
    ap.add_argument("--out", default=None, help="default: benchmarks/results_identify_contexts.json for "
                                                "identify_lookup, results_identify_contexts_<tail>.json for identify_lookup_<tail>")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--held-out", type=int, default=16, help="contexts drawn inside the envelope (default: %(default)s)")
    ap.add_argument("--held-out-seed", type=int, default=HELD_OUT_SEED,
                    help="their Sobol seed (default: %(default)s; 17: a second set, 19: a third)")
    args = ap.parse_args(argv)
    if args.held_out < 0:
        ap.error(f"--held-out={args.held_out} must be >= 0")
    from agents.context_estimator import TEST_SEED, TRAIN_SEED

    if args.held_out_seed in (TRAIN_SEED, TEST_SEED, *RULE_SEEDS):
        ap.error(f"--held-out-seed={args.held_out_seed} draws the estimator's (11, 12) or the library rules' (13, 15) "
                 "contexts; take another seed")
    ff = args.feedforward
    out_path = Path(args.out) if args.out else results_path(ff)
    from agents.context_estimator import sample_contexts
    from agents.evaluation.context_report import context_entry, earlier_default_iqm
    from agents.evaluation.contexts import CONTEXT_GRID

    t0 = time.time()
    summary = json.loads(ENVELOPE.read_text())
    committed = summary["contexts"]
    fixed_kg = float(summary["envelope"]["fixed_design_kg"])
    lookup = json.loads(LOOKUP_CONTEXTS.read_text())["contexts"]
    entries = [context_entry(committed, c) for c, _ in CONTEXT_GRID]
    held = sample_contexts(args.held_out, args.held_out_seed) if args.held_out else []
    with ProcessPoolExecutor(args.workers) as ex:
        found = list(ex.map(_context, [(c, e["passive_optimum_kg"], ff) for (c, _), e in zip(CONTEXT_GRID, entries)]))
        held_rows = list(ex.map(_held_out, [(c, fixed_kg, ff) for c in held]))
    out = {"feedforward": ff, "shift_hz": SHIFT_HZ, "fixed_design_kg": fixed_kg, "contexts": [], "held_out": held_rows,
           "held_out_seed": args.held_out_seed}
    for (ctx, split), e, r in zip(CONTEXT_GRID, entries, found):
        ref = e["passive_optimum_band_peak_m"]
        sref = r["shifted_passive"]["band_peak_m"]
        est = r["grid"]["estimate"]
        err = {"excitation_amplitude_rel": float(np.max(np.abs(np.array(est["excitation_amplitude"]) /
                                                             ctx["excitation_amplitude"] - 1))),
               "friction_coefficient_abs": float(np.max(np.abs(np.array(est["friction_coefficient"]) -
                                                              ctx["friction_coefficient"]))),
               "contact_stiffness_rel": float(np.max(np.abs(np.array(est["contact_stiffness"]) /
                                                          ctx["contact_stiffness"] - 1)))}
        opt_row = {x["name"]: x for x in e["rows"]}["passive_optimum"]
        r.update(context=ctx, split=split, passive_optimum_band_peak_m=ref,
                 passive_optimum_root_stress_pa=opt_row["band_peak_stress_pa"],
                 vs_passive_optimum_pct=100.0 * (r["grid"]["band_peak_m"] / ref - 1.0),
                 vs_fixed_design_pct=100.0 * (r["grid"]["band_peak_m"] / e["fixed_design_band_peak_m"] - 1.0),
                 shifted_vs_passive_optimum_pct=100.0 * (r["shifted"]["band_peak_m"] / sref - 1.0),
                 largest_estimate_error=err,
                 nominal_table_pct=context_entry(lookup, ctx)["nominal_table"]["vs_passive_optimum_pct"],
                 sac_iqm_pct=earlier_default_iqm(ROOT, ctx))
        out["contexts"].append(r)
        print(f"{split:13s} {ctx}: {r['vs_passive_optimum_pct']:+.1f} % (shifted grid "
              f"{r['shifted_vs_passive_optimum_pct']:+.1f} %); estimate within {100 * err['excitation_amplitude_rel']:.1f} %,"
              f" mu {err['friction_coefficient_abs']:.3f}, k {100 * err['contact_stiffness_rel']:.1f} %; blind table "
              f"{r['nominal_table_pct']:+.1f} %, SAC IQM {r['sac_iqm_pct']:+.1f} %", flush=True)
    for split in ("interpolation", "extrapolation"):
        rows = [r for r in out["contexts"] if r["split"] == split]
        out[f"{split}_mean_pct"] = float(np.mean([r["vs_passive_optimum_pct"] for r in rows]))
        out[f"{split}_worst_pct"] = float(np.max([r["vs_passive_optimum_pct"] for r in rows]))
        out[f"{split}_shifted_mean_pct"] = float(np.mean([r["shifted_vs_passive_optimum_pct"] for r in rows]))
        out[f"{split}_shifted_worst_pct"] = float(np.max([r["shifted_vs_passive_optimum_pct"] for r in rows]))
        out[f"{split}_vs_fixed_design_mean_pct"] = float(np.mean([r["vs_fixed_design_pct"] for r in rows]))
    for r in held_rows:
        c = r["context"]
        print(f"held out      A {c['excitation_amplitude']:.0f}, mu {c['friction_coefficient']:.3f}, k "
              f"{c['contact_stiffness']:.2e}: {r['vs_passive_optimum_pct']:+.1f} % (passive optimum "
              f"{r['passive']['mass_kg']:g} kg)", flush=True)
    if held_rows:
        v = [r["vs_passive_optimum_pct"] for r in held_rows]
        out["held_out_mean_pct"], out["held_out_worst_pct"] = float(np.mean(v)), float(np.max(v))
        out["held_out_vs_fixed_design_mean_pct"] = float(np.mean([r["vs_fixed_design_pct"] for r in held_rows]))
        print(f"held out: mean {out['held_out_mean_pct']:+.1f} %, worst {out['held_out_worst_pct']:+.1f} %")
    out["wall_time_s"] = round(time.time() - t0, 1)
    out_path.write_text(json.dumps(out, indent=1))
    print(f"interpolation: mean {out['interpolation_mean_pct']:+.1f} %, worst {out['interpolation_worst_pct']:+.1f} %; "
          f"shifted grid: mean {out['interpolation_shifted_mean_pct']:+.1f} %, worst "
          f"{out['interpolation_shifted_worst_pct']:+.1f} %. wrote {out_path} in {out['wall_time_s']} s")
    return out


if __name__ == "__main__":
    main()
