"""Do the brake's SAC seeds learn? Their return on their own training objective.

    python benchmarks/brake_training_objective.py [--out PATH]
        (default: benchmarks/results_brake_training_objective.json)

For each run of ``docs/results/models_brake`` (``actuation="brake"``, the nominal-only SAC
configuration): the mean return, with the run's own reward, on the first 8 evaluation
episodes of its evaluation env (seed + ``EVAL_SEED_OFFSET``, the episodes its
``passive_eval_return`` was measured on) of the passive damper (the released brake), of the
run's untrained networks (``agents.evaluation.models.untrained_sac``: the same seeding, no
learning) and of its final model. Higher is better.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np
import yaml

ROOT = Path(__file__).resolve().parents[1]
RUNS = ROOT / "docs" / "results" / "models_brake"
OUT = Path(__file__).with_name("results_brake_training_objective.json")


def returns(run: Path) -> dict:
    import torch
    from stable_baselines3 import SAC
    from stable_baselines3.common.evaluation import evaluate_policy

    from agents import training
    from agents.evaluation.models import untrained_sac
    from agents.training.baseline import passive_eval_return

    torch.set_num_threads(1)
    cfg = yaml.safe_load((run / "config.yml").read_text())
    kw, env_id, seed = cfg["env_kwargs"], cfg["env_id"], cfg["seed"]

    def venv():
        return training.make_envs(2, seed + training.EVAL_SEED_OFFSET, kw, "native", evaluation=True,
                                  env_id=env_id)[0]

    def mean(policy) -> float:
        return float(evaluate_policy(policy, venv(), n_eval_episodes=8, deterministic=True, warn=False)[0])

    return {"seed": seed, "passive": passive_eval_return(env_id, kw, venv(), 8),
            "untrained": mean(untrained_sac(cfg, seed)), "trained": mean(SAC.load(run / "model.zip", device="cpu"))}


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default=str(OUT))
    ap.add_argument("--runs", default=str(RUNS), help="the folder of the sac_seed* runs (default: %(default)s)")
    args = ap.parse_args(argv)
    runs = sorted(Path(args.runs).glob("sac_seed*"), key=lambda p: int(p.name.removeprefix("sac_seed")))
    rows = [returns(run) for run in runs]
    for r in rows:
        print(f"seed {r['seed']}: passive {r['passive']:.1f}, untrained {r['untrained']:.1f}, trained {r['trained']:.1f}")
    gain = [100 * (r["trained"] / r["passive"] - 1) for r in rows]  # returns are negative: a less negative one is better
    out = {"runs": rows, "trained_vs_passive_pct": gain,
           "trained_beats_passive": int(sum(r["trained"] > r["passive"] for r in rows)),
           "trained_beats_untrained": int(sum(r["trained"] > r["untrained"] for r in rows)), "n": len(rows),
           "median_trained_vs_passive_pct": float(np.median(gain))}
    print(f"trained beats the passive damper in {out['trained_beats_passive']} of {len(rows)} runs and its untrained "
          f"networks in {out['trained_beats_untrained']}; return change against the passive damper: "
          + ", ".join(f"{g:+.1f} %" for g in gain))
    Path(args.out).write_text(json.dumps(out, indent=1) + "\n")
    return out


if __name__ == "__main__":
    main()
