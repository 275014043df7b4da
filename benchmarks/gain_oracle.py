"""What level adaptation of the nominal lookup table can buy: the best fixed gain per context.

    python benchmarks/gain_oracle.py [--out benchmarks/results_gain_oracle.json] [--workers 2]   # about 3 min

At each context of ``agents.evaluation.contexts.CONTEXT_GRID``, on its 20 frequencies and the
3 s protocol, the nominal table (``damper_env/envs/data/lookup_schedules.json``) is played with
every load and the command's ceiling times a gain g held from the first decision
(``damper_env.envs.feedforward.fixed_gain_table``), for g on a grid of 0.15-1 and then a
golden-section refinement around the grid's best; and, from the same runs, a gain per frequency
(at each frequency the best of the gains tried there). The best g per context is an oracle: it is
chosen on the evaluation grid with the context known. It bounds what any controller that only
re-scales the table can reach there: the level-adaptive table (``feedforward="adaptive_lookup"``,
which estimates g from the response) and a learned gain alike. Figures against each context's
passive optimum from ``docs/results/envelope/summary.json``, beside the table alone and the
level-adaptive table from ``benchmarks/results_lookup_contexts.json`` (not recomputed).
"""

from __future__ import annotations

import argparse
import json
import math
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
ENVELOPE = ROOT / "docs" / "results" / "envelope" / "summary.json"
LOOKUP_CONTEXTS = ROOT / "benchmarks" / "results_lookup_contexts.json"
GRID = (0.15, 0.2, 0.25, 0.3, 0.35, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0)
REFINE = 4  # golden-section steps between the grid's neighbours of its best gain


def _response(ctx: dict, gain: float) -> np.ndarray:
    from agents.evaluation import EvalSettings
    from agents.evaluation.contexts import context_frequency_grid
    from agents.evaluation.rollouts import evaluate_cycle_policy
    from agents.policies import ConstantPolicy
    from damper_env.envs.feedforward import fixed_gain_table
    from damper_env.envs.per_cycle import SemiActiveDamperCycleEnv

    env = SemiActiveDamperCycleEnv()
    table = fixed_gain_table(gain, env.batch.harmonics, env.batch.action_for_schedule)
    f, b = context_frequency_grid()
    zero = ConstantPolicy(np.zeros(env.action_space.shape))
    fr = evaluate_cycle_policy(zero, f, b, EvalSettings(), {"contexts": ctx, "feedforward": table})
    return np.asarray(fr.tip_amplitude, float)  # every frequency of the grid is in the band


def _search(ctx: dict) -> dict:
    tips = {g: _response(ctx, g) for g in GRID}
    peaks = {g: float(t.max()) for g, t in tips.items()}
    k = GRID.index(min(peaks, key=peaks.get))
    lo, hi = GRID[max(k - 1, 0)], GRID[min(k + 1, len(GRID) - 1)]
    phi = (math.sqrt(5.0) - 1.0) / 2.0
    a, b = hi - phi * (hi - lo), lo + phi * (hi - lo)
    for _ in range(REFINE):
        for g in (a, b):
            if g not in peaks:
                tips[g] = _response(ctx, g)
                peaks[g] = float(tips[g].max())
        if peaks[a] <= peaks[b]:
            hi, b, a = b, a, hi - phi * (hi - lo)
        else:
            lo, a, b = a, b, lo + phi * (hi - lo)
    best = min(peaks, key=peaks.get)
    # a gain per frequency: at each frequency the best of the gains tried there
    per_f = np.min(np.stack(list(tips.values())), axis=0)
    gains = np.array(list(tips))[np.argmin(np.stack(list(tips.values())), axis=0)]
    return {"context": ctx, "best_gain": best, "band_peak_m": peaks[best],
            "band_peak_by_gain_m": {f"{g:.4f}": v for g, v in sorted(peaks.items())},
            "per_frequency": {"band_peak_m": float(per_f.max()), "gains": gains.tolist(),
                              "tip_amplitude_m": per_f.tolist()}}


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=(__doc__ or "").strip().splitlines()[0])
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "results_gain_oracle.json"))
    ap.add_argument("--workers", type=int, default=2)
    args = ap.parse_args(argv)
    from agents.evaluation.context_report import context_entry, earlier_default_iqm
    from agents.evaluation.contexts import CONTEXT_GRID

    t0 = time.time()
    committed = json.loads(ENVELOPE.read_text())["contexts"]
    lookup = json.loads(LOOKUP_CONTEXTS.read_text())["contexts"]
    with ProcessPoolExecutor(args.workers) as ex:
        found = list(ex.map(_search, [c for c, _ in CONTEXT_GRID]))
    out = {"gain_grid": list(GRID), "refine_steps": REFINE, "contexts": []}
    for (ctx, split), r in zip(CONTEXT_GRID, found):
        c, lk = context_entry(committed, ctx), context_entry(lookup, ctx)
        ref = c["passive_optimum_band_peak_m"]
        r["per_frequency"]["vs_passive_optimum_pct"] = 100.0 * (r["per_frequency"]["band_peak_m"] / ref - 1.0)
        r.update(split=split, passive_optimum_band_peak_m=ref,
                 vs_passive_optimum_pct=100.0 * (r["band_peak_m"] / ref - 1.0),
                 nominal_table_pct=lk["nominal_table"]["vs_passive_optimum_pct"],
                 adaptive_table_pct=lk["adaptive_table"]["vs_passive_optimum_pct"],
                 sac_iqm_pct=earlier_default_iqm(ROOT, ctx))
        out["contexts"].append(r)
        print(f"{split:13s} {ctx}: best gain {r['best_gain']:.3f}, {r['vs_passive_optimum_pct']:+.1f} %; a gain per "
              f"frequency {r['per_frequency']['vs_passive_optimum_pct']:+.1f} % (table "
              f"{r['nominal_table_pct']:+.1f}, adaptive {r['adaptive_table_pct']:+.1f}, SAC IQM {r['sac_iqm_pct']:+.1f})",
              flush=True)
    out["wall_time_s"] = round(time.time() - t0, 1)
    Path(args.out).write_text(json.dumps(out, indent=1))
    print(f"wrote {args.out} in {out['wall_time_s']} s")
    return out


if __name__ == "__main__":
    main()
