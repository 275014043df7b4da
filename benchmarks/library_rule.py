"""Validation of the identifying table's stiffness rule (``identify_lookup_mu_k``).

    python benchmarks/library_rule.py [--out benchmarks/results_library_rule.json] [--workers 2]

The larger library (``damper_env.envs.feedforward.LIBRARIES``) holds tables at k = 1e8 and
0.5e8 N/m; between them, which one to play is a choice the distance makes
(``ContextIdentifyingTable.choose``). With the same factor both ways the soft table is chosen up
to 0.71e8 N/m, and on the identifying table's held-out contexts it played worse than the stiff
one at 0.65-0.7e8 N/m. This benchmark chose ``LIBRARY_STIFFER_FACTOR`` on contexts kept for that
purpose: the first 14 of 64 scrambled Sobol draws of the envelope (seed ``SEED``; the grid's,
the held-out contexts' (7) and the estimator's (11, 12) are other draws) with k < 1e8 N/m. At
each, the table alone (the zero residual) on the envelope grid, the 3 s protocol, against that
context's passive optimum found in time (``identify_contexts._passive_walk``), for each factor.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "benchmarks"))
from identify_contexts import RULE_SEEDS  # noqa: E402

#: the Sobol seed of the validation contexts
SEED = RULE_SEEDS[0]
#: the factors tried (None: LIBRARY_STIFFNESS_FACTOR both ways)
FACTORS = (None, 1.6, 1.5, 1.4, 1.25)


def _run(ctx: dict) -> dict:
    from identify_contexts import _passive_walk

    from agents.evaluation import EvalSettings
    from agents.evaluation.contexts import context_frequency_grid
    from agents.evaluation.rollouts import evaluate_cycle_policy
    from agents.policies import ConstantPolicy
    from damper_env.envs.per_cycle import SemiActiveDamperCycleEnv

    f, b = context_frequency_grid()
    ff = SemiActiveDamperCycleEnv(feedforward="identify_lookup_mu_k").batch.feedforward
    out = {"context": ctx, "passive": _passive_walk(ctx, f, b), "vs_passive_optimum_pct": {}}
    for fac in FACTORS:
        kw = {"contexts": ctx, "feedforward": dataclasses.replace(ff, stiffer_factor=fac)}
        r = evaluate_cycle_policy(ConstantPolicy(np.zeros(5)), f, b, EvalSettings(), kw)
        out["vs_passive_optimum_pct"][str(fac)] = 100.0 * (float(r.band_peak) / out["passive"]["band_peak_m"] - 1.0)
    return out


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=(__doc__ or "").strip().splitlines()[0])
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "results_library_rule.json"))
    ap.add_argument("--workers", type=int, default=2)
    args = ap.parse_args(argv)
    from agents.context_estimator import sample_contexts
    from damper_env.envs.feedforward import LIBRARY_STIFFER_FACTOR

    t0 = time.time()
    ctxs = [c for c in sample_contexts(64, SEED) if c["contact_stiffness"] < 1e8][:14]
    with ProcessPoolExecutor(args.workers) as ex:
        rows = list(ex.map(_run, ctxs))
    out = {"seed": SEED, "chosen_factor": LIBRARY_STIFFER_FACTOR, "contexts": rows, "by_factor": {}}
    for fac in FACTORS:
        v = [r["vs_passive_optimum_pct"][str(fac)] for r in rows]
        out["by_factor"][str(fac)] = {"mean_pct": float(np.mean(v)), "worst_pct": float(np.max(v))}
        print(f"factor {fac}: mean {np.mean(v):+.1f} %, worst {np.max(v):+.1f} %", flush=True)
    out["wall_time_s"] = round(time.time() - t0, 1)
    Path(args.out).write_text(json.dumps(out, indent=1))
    print(f"wrote {args.out} in {out['wall_time_s']} s")
    return out


if __name__ == "__main__":
    main()
