"""Which table of an identifying library to play, checked on validation contexts.

    python benchmarks/library_choice.py [--library identify_lookup_dense] [--seed 15] [--n 32]
        [--out benchmarks/results_library_choice.json] [--workers 2]
    python benchmarks/library_choice.py --rescore benchmarks/results_library_choice.json   # the rules only

An identifying table (``damper_env.envs.feedforward.ContextIdentifyingTable``) plays, after the
first ``ID_CYCLES`` decisions, the library's table nearest to the estimated context (``choose``),
scaled to the estimated level. The estimate is made under the nominal table, so it does not
depend on which table is played afterwards; and at one frequency the response depends only on the
table chosen there. So this benchmark plays *every* table of the library at each validation
context, alone (a one-table library: the same estimate, the same gain), on the envelope grid with
the 3 s protocol and the zero residual, and records the tips per frequency and the estimates.
Any choice rule's band peak is then exact, offline: at each frequency the tip of the table the rule
picks for that frequency's estimate. The rules tried are ``RULES`` (down factor, stiffer factor,
mu scale),
scored by the worst context's band peak against its passive optimum (found in time, as
``identify_contexts`` does), then by the mean. Beside them, the best single table per context
(an oracle that knows the context) tells what the library itself allows.

The validation contexts are scrambled Sobol draws of the envelope (``agents.context_estimator.
sample_contexts``, seed ``--seed``): not the grid's, nor the held-out sets' (7, 17, 19), the
estimator's (11, 12) or the stiffness rule's (13).
"""

from __future__ import annotations

import argparse
import dataclasses
import itertools
import json
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "benchmarks"))
from identify_contexts import HELD_OUT_SEEDS, RULE_SEEDS  # noqa: E402

from agents.context_estimator import TEST_SEED, TRAIN_SEED  # noqa: E402

#: Sobol seeds that other benchmarks or the estimator use, refused here: the held-out sets, the
#: estimator's and library_rule.py's (this benchmark's own, RULE_SEEDS[1], is its default)
RESERVED_SEEDS = (*HELD_OUT_SEEDS, TRAIN_SEED, TEST_SEED, RULE_SEEDS[0])
#: the choice rules tried: (down_factor, stiffer_factor, mu_scale) of ContextIdentifyingTable (None: as in choose)
RULES = tuple(itertools.product((None, 2.0, 3.0, 4.0, 6.0), (None, 1.5, 1.25), (0.1, 0.07, 0.15)))


def _library(name: str):
    from damper_env.envs.per_cycle import SemiActiveDamperCycleEnv

    return SemiActiveDamperCycleEnv(feedforward=name).batch.feedforward


def _run(args) -> dict:
    ctx, name = args
    from identify_contexts import _passive_walk

    from agents.evaluation import EvalSettings
    from agents.evaluation.contexts import context_frequency_grid
    from agents.evaluation.rollouts import evaluate_cycle_policy
    from agents.policies import ConstantPolicy
    from damper_env.envs.cycle_vector import DamperCycleVectorEnv
    from damper_env.envs.feedforward import ESTIMATED_CONTEXT, ID_CYCLES

    f, b = context_frequency_grid()
    ff = _library(name)
    zero = ConstantPolicy(np.zeros(5))
    out = {"context": ctx, "passive": _passive_walk(ctx, f, b), "tables": []}
    for c, t in zip(ff.library_contexts, ff.library_tables):
        one = dataclasses.replace(ff, library_contexts=(c,), library_tables=(t,))
        r = evaluate_cycle_policy(zero, f, b, EvalSettings(), {"contexts": ctx, "feedforward": one})
        out["tables"].append({"context": c, "tip_amplitude_m": np.asarray(r.tip_amplitude, float).tolist(),
                              "band_peak_m": float(r.band_peak)})
    n = len(f)
    venv = DamperCycleVectorEnv(num_envs=n, max_episode_steps=None, contexts=ctx, feedforward=ff)
    venv.reset_many([EvalSettings().seed] * n, [{"excitation_frequency": float(x)} for x in f])
    for _ in range(ID_CYCLES):
        *_, info = venv.step(np.zeros((n, 5)))
    out["estimate"] = info["context_estimate"].tolist()
    out["estimate_names"] = list(ESTIMATED_CONTEXT)
    out["in_band"] = np.asarray(b, bool).tolist()
    out["in_estimator_band"] = ff.in_band(f).tolist()
    return out


def rule_band_peaks(ff, rows: list[dict], rule: tuple) -> list[float]:
    """Each context's band peak (m) under the choice rule (down_factor, stiffer_factor, mu_scale): at each
    frequency the tip of the table ``choose`` picks for that frequency's estimate (outside the
    estimator's band the nominal table, index 0, plays on)."""
    rule = dataclasses.replace(ff, **dict(zip(("down_factor", "stiffer_factor", "mu_scale"), rule)))
    peaks = []
    for r in rows:
        tips = np.array([t["tip_amplitude_m"] for t in r["tables"]])
        pick = [rule.choose(e)[0] if inb else 0 for e, inb in zip(r["estimate"], r["in_estimator_band"])]
        tip = tips[pick, np.arange(tips.shape[1])]
        peaks.append(float(np.max(tip[np.asarray(r["in_band"], bool)])))
    return peaks


def _pct(peak: float, row: dict) -> float:
    return 100.0 * (peak / row["passive"]["band_peak_m"] - 1.0)


def _score(per_context_pct: list[float]) -> dict:
    """Per-context figures (% against each context's passive optimum), their mean and the worst."""
    return {"per_context_pct": per_context_pct, "mean_pct": float(np.mean(per_context_pct)),
            "worst_pct": float(np.max(per_context_pct))}


def main(argv=None) -> dict:
    from damper_env.envs.feedforward import LIBRARIES, LIBRARY_MU_SCALE, LIBRARY_RULES

    ap = argparse.ArgumentParser(description=(__doc__ or "").strip().splitlines()[0])
    ap.add_argument("--library", default="identify_lookup_dense", choices=list(LIBRARIES))
    ap.add_argument("--seed", type=int, default=RULE_SEEDS[1])
    ap.add_argument("--n", type=int, default=32)
    ap.add_argument("--out", default=None, help="default: benchmarks/results_library_choice.json")
    ap.add_argument("--compare", default="identify_lookup_mu_k", choices=list(LIBRARIES),
                    help="a smaller library whose tables are the first of --library's, scored with its own rule")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--rescore", default=None, metavar="FILE",
                    help="score the rules again on this output's played tables, without playing them (writes FILE)")
    args = ap.parse_args(argv)
    old = json.loads(Path(args.rescore).read_text()) if args.rescore else None
    if old is not None:  # the file says which library and seed it played
        args.library, args.seed, args.out = old["library"], old["seed"], args.rescore
    small, large = LIBRARIES[args.compare], LIBRARIES[args.library]
    if large[: len(small)] != small:
        ap.error(f"--compare {args.compare}: its tables {list(small)} are not the first of {args.library}'s")
    if args.seed in RESERVED_SEEDS:
        ap.error(f"--seed {args.seed} is reserved (seeds {list(RESERVED_SEEDS)} are other sets' draws)")
    if args.n < 1:
        ap.error(f"--n {args.n} must be a positive number of contexts")
    from agents.context_estimator import sample_contexts

    t0 = time.time()
    if old is not None:
        rows = old["contexts"]
        if len(rows[0]["tables"]) != 1 + len(large):
            ap.error(f"--rescore {args.rescore}: {len(rows[0]['tables'])} tables played, {args.library} has "
                     f"{1 + len(large)}")
    else:
        ctxs = sample_contexts(args.n, args.seed)
        with ProcessPoolExecutor(args.workers) as ex:
            rows = list(ex.map(_run, [(c, args.library) for c in ctxs]))
    ff = _library(args.library)
    out = {"library": args.library, "seed": args.seed, "contexts": rows, "by_rule": [], "best_table": {}}
    for rule in RULES:
        peaks = rule_band_peaks(ff, rows, rule)
        out["by_rule"].append({"rule": list(rule), **_score([_pct(p, r) for p, r in zip(peaks, rows)])})
    out["by_rule"].sort(key=lambda x: (x["worst_pct"], x["mean_pct"]))
    for x in out["by_rule"][:10]:
        print(f"rule (down, stiffer, mu scale) {tuple(x['rule'])}: worst {x['worst_pct']:+.1f} %, "
              f"mean {x['mean_pct']:+.1f} %", flush=True)
    for key, name in (("chosen", args.library), ("compared", args.compare)):
        # the library's own rule, its mu scale written out (None there means LIBRARY_MU_SCALE)
        down, stiffer, mu_scale = LIBRARY_RULES[name]
        rule = (down, stiffer, LIBRARY_MU_SCALE if mu_scale is None else mu_scale)
        sub = [dict(r, tables=r["tables"][: 1 + len(LIBRARIES[name])]) for r in rows]  # the nominal table and its own
        lib = ff if name == args.library else _library(name)
        out[key] = {"library": name, "rule": list(rule),
                    **_score([_pct(p, r) for p, r in zip(rule_band_peaks(lib, sub, rule), sub)])}
        print(f"{name} with its rule {rule}: worst {out[key]['worst_pct']:+.1f} %, mean {out[key]['mean_pct']:+.1f} %")
    out["best_table"] = _score([min(_pct(t["band_peak_m"], r) for t in r["tables"]) for r in rows])
    print(f"best single table per context: mean {out['best_table']['mean_pct']:+.1f} %, "
          f"worst {out['best_table']['worst_pct']:+.1f} %")
    out["wall_time_s"] = old["wall_time_s"] if old is not None else round(time.time() - t0, 1)
    path = Path(args.out) if args.out else ROOT / "benchmarks" / "results_library_choice.json"
    path.write_text(json.dumps(out, indent=1))
    print(f"wrote {path} in {out['wall_time_s']} s")
    return out


if __name__ == "__main__":
    main()
