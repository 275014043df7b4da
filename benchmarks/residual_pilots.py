"""Residual learning around the lookup table (issue 23, item 2): two-seed pilots, measured.

    python benchmarks/residual_pilots.py [--runs docs/results/residual_pilots] [--out benchmarks/results_residual_pilots.json]

Each run folder under ``--runs`` holds a SAC model trained with ``feedforward="lookup"``: the
action is a residual on the nominal lookup table (``damper_env.envs.feedforward``), so its
zero action, and roughly its untrained policy, is the ``optimal_schedule_table`` controller.
Two pilots of two seeds each (``README``, Across the operating envelope, gives the commands):
``envelope_seed*`` (the default run's configuration plus the table) and ``nominal_seed*``
(the nominal-only variant plus the table, 40k decisions). For each model:

* runs trained across the envelope: the band peak at each context of
  ``agents.evaluation.contexts.CONTEXT_GRID`` (20 frequencies, the 3 s protocol), against that
  context's passive optimum read from ``docs/results/envelope/summary.json``, beside the table
  alone and the same seed of the default run, read from the same file and from
  ``benchmarks/results_lookup_contexts.json`` (not recomputed);
* every run: the band peak at the nominal point on ``evaluate.py``'s 48-frequency grid,
  against the passive optimum there (``docs/results/summary.json``);
* every run: the training objective, the mean return on the run's own 8 evaluation episodes
  (its ``EvalCallback`` episodes), of the passive damper, the table alone and the model,
  beside the same seed of the plain run (no table; ``docs/results/models_envelope`` or
  ``docs/results/models``, its ``final_eval_return`` on the same episodes).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np
import yaml

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

ENVELOPE = ROOT / "docs" / "results" / "envelope" / "summary.json"
NOMINAL = ROOT / "docs" / "results" / "summary.json"
LOOKUP_CONTEXTS = ROOT / "benchmarks" / "results_lookup_contexts.json"


def _context_peak(args) -> tuple[str, int, float]:
    from agents.evaluation import EvalSettings
    from agents.evaluation.contexts import CONTEXT_GRID, context_frequency_grid
    from agents.evaluation.models import evaluate_model

    path, c = args
    f, b = context_frequency_grid()
    return path, c, evaluate_model(path, f, b, EvalSettings(), "m", context=CONTEXT_GRID[c][0]).band_peak


def _nominal_peak(path: str) -> tuple[str, float, float]:
    from agents.evaluation import EvalSettings
    from agents.evaluation.models import evaluate_model
    from agents.evaluation.protocol import frequency_grid

    kw = yaml.safe_load((Path(path).parent / "config.yml").read_text())["env_kwargs"]
    nominal = {"excitation_amplitude": 120.0, "friction_coefficient": 0.3, "contact_stiffness": 1e8}
    f, b = frequency_grid()
    fr = evaluate_model(path, f, b, EvalSettings(), "m", context=nominal if kw.get("contexts") else None)
    return path, fr.band_peak, fr.peak_frequency


def _returns(path: str) -> tuple[str, dict]:
    """Mean returns on the run's evaluation episodes: passive (without the table), the table, the model."""
    import torch
    from stable_baselines3 import SAC
    from stable_baselines3.common.evaluation import evaluate_policy

    from agents import training
    from agents.policies import ConstantPolicy
    from agents.training.baseline import passive_eval_return

    torch.set_num_threads(1)
    cfg = yaml.safe_load((Path(path).parent / "config.yml").read_text())
    kw, env_id, seed = cfg["env_kwargs"], cfg["env_id"], cfg["seed"] + training.EVAL_SEED_OFFSET
    plain = {k: v for k, v in kw.items() if k != "feedforward"}

    def venv(kwargs):
        return training.make_envs(2, seed, kwargs, "native", evaluation=True, env_id=env_id)[0]

    out = {"passive": passive_eval_return(env_id, plain, venv(plain), 8)}
    zero = ConstantPolicy(np.zeros(venv(kw).action_space.shape[0]))
    out["table"] = float(evaluate_policy(zero, venv(kw), n_eval_episodes=8, deterministic=True, warn=False)[0])
    out["model"] = float(evaluate_policy(SAC.load(path, device="cpu"), venv(kw), n_eval_episodes=8,
                                         deterministic=True, warn=False)[0])
    return path, out


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=(__doc__ or "").strip().splitlines()[0])
    ap.add_argument("--runs", default=str(ROOT / "docs" / "results" / "residual_pilots"))
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "results_residual_pilots.json"))
    ap.add_argument("--workers", type=int, default=2)
    args = ap.parse_args(argv)
    from agents.evaluation.context_report import context_entry
    from agents.evaluation.contexts import CONTEXT_GRID

    t0 = time.time()
    runs = sorted(Path(args.runs).glob("*/model.zip"))
    if not runs:
        raise SystemExit(f"error: no */model.zip under --runs {args.runs}")
    envelope = json.loads(ENVELOPE.read_text())["contexts"]
    lookup = json.loads(LOOKUP_CONTEXTS.read_text())["contexts"]
    nominal_ref = next(c for c in json.loads(NOMINAL.read_text())["controllers"]
                       if c["name"] == "passive_optimum")["band_peak_tip_amplitude_m"]
    paths = [str(p) for p in runs]
    ctx_runs = [p for p in paths if yaml.safe_load((Path(p).parent / "config.yml").read_text())["env_kwargs"].get(
        "contexts")]
    with ProcessPoolExecutor(args.workers) as ex:
        ctx = list(ex.map(_context_peak, [(p, c) for p in ctx_runs for c in range(len(CONTEXT_GRID))]))
        nom = list(ex.map(_nominal_peak, paths))
        ret = list(ex.map(_returns, paths))
    out = {"nominal_passive_optimum_band_peak_m": nominal_ref, "runs": {}}
    for p in paths:
        cfg = yaml.safe_load((Path(p).parent / "config.yml").read_text())
        label = Path(p).parent.name
        r = {"seed": cfg["seed"], "env_kwargs": cfg["env_kwargs"], "timesteps": cfg["timesteps_done"],
             "wall_time_s": cfg["wall_time_s"]}
        _, peak, pf = next(x for x in nom if x[0] == p)
        r["nominal_grid"] = {"band_peak_m": peak, "peak_frequency_hz": pf,
                             "vs_passive_optimum_pct": 100.0 * (peak / nominal_ref - 1.0)}
        r["returns"] = next(x for x in ret if x[0] == p)[1]
        # the same seed of the plain run (no table) of the same configuration, committed
        plain_dir = ROOT / "docs" / "results" / ("models_envelope" if p in ctx_runs else "models") / f"sac_seed{cfg['seed']}"
        r["plain_run"] = str(plain_dir.relative_to(ROOT))
        r["returns"]["plain_run"] = yaml.safe_load((plain_dir / "config.yml").read_text())["final_eval_return"]
        if p not in ctx_runs:
            row = next(c for c in json.loads(NOMINAL.read_text())["controllers"] if c["name"] == f"sac_seed{cfg['seed']}")
            r["nominal_grid"]["plain_run_pct"] = row["vs_passive_optimum_pct"]
        if p in ctx_runs:
            rows = []
            for c, (cx, split) in enumerate(CONTEXT_GRID):
                peak = next(x for x in ctx if x[0] == p and x[1] == c)[2]
                e = context_entry(envelope, cx)
                ref = e["passive_optimum_band_peak_m"]
                same_seed = {x["name"]: x for x in e["rows"]}.get(f"sac_seed{cfg['seed']}")
                rows.append({"context": cx, "split": split, "band_peak_m": peak,
                             "vs_passive_optimum_pct": 100.0 * (peak / ref - 1.0),
                             "table_alone_pct": context_entry(lookup, cx)["nominal_table"]["vs_passive_optimum_pct"],
                             "default_same_seed_pct": same_seed["vs_passive_optimum_pct"] if same_seed else None})
            r["contexts"] = rows
            interp = [x for x in rows if x["split"] == "interpolation"]
            r["interpolation_mean_pct"] = float(np.mean([x["vs_passive_optimum_pct"] for x in interp]))
            r["interpolation_worst_pct"] = float(max(x["vs_passive_optimum_pct"] for x in interp))
            r["default_same_seed_interpolation_mean_pct"] = float(np.mean([x["default_same_seed_pct"] for x in interp]))
        out["runs"][label] = r
        print(label, f"nominal grid {r['nominal_grid']['vs_passive_optimum_pct']:+.1f} %",
              f"interpolation mean {r.get('interpolation_mean_pct', float('nan')):+.1f} %",
              "returns", {k: round(v, 1) for k, v in r["returns"].items()}, flush=True)
    out["wall_time_s"] = round(time.time() - t0, 1)
    Path(args.out).write_text(json.dumps(out, indent=1))
    print(f"wrote {args.out} in {out['wall_time_s']} s")
    return out


if __name__ == "__main__":
    main()
