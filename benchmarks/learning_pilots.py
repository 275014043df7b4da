"""Pilots of issue 23, item 2 (learning that reaches the optimum): two seeds each, measured.

    python benchmarks/learning_pilots.py [--runs docs/results/learning_pilots] [--out benchmarks/results_learning_pilots.json]

Each run folder under ``--runs`` holds a SAC model of one pilot (``README``, Results, gives
the commands); its name says which:

* ``residual_envelope_seed*``: the default run plus ``feedforward="lookup"``: the action is a
  residual on the nominal lookup table (``damper_env.envs.feedforward``), whose zero action
  is the ``optimal_schedule_table`` controller;
* ``residual_nominal_seed*``: the nominal-only variant plus the table, 40k decisions;
* ``maxblade_nominal_seed*``: the nominal-only variant with ``reward_blades="max"``: the reward
  counts the larger blade, as the band peak does;
* ``lowentropy_nominal_seed*`` and ``lowentropy_residual_nominal_seed*``: the nominal-only
  variant, plain and with the table, with SAC's target entropy at -20 instead of -5 (minus the
  action's size): a policy about twenty times less spread;
* ``rpl_residual_nominal_seed*``: residual policy learning proper (``agents.residual``:
  ``ResidualMlpPolicy``, the zero residual at the start with a spread of 0.02, the actor held
  for the first 5000 gradient steps while the critic learns; target entropy -20), with the
  default reward; ``rplmax_residual_nominal_seed*``: the same with ``reward_blades="max"``;
  ``rplmaxslow_residual_nominal_seed*``: that with the actor's learning rate a tenth of the
  critic's (``actor_lr_scale=0.1``);
* ``maxlong_nominal_seed*``: the ``maxblade`` pilot trained twice as long (80k decisions) with
  the learning rate decaying linearly to 0 (``lin_1e-3``), issue 23's "longer training or a
  schedule on the learning rate";
* ``peakmax_nominal_seed*`` and ``peakrplmax_residual_nominal_seed*``: the ``maxblade`` and
  ``rplmax_residual`` pilots with ``resonance_fraction=0.9`` (nine episodes in ten drawn in the
  22.75-24.25 Hz resonance window, instead of one in two): frequency sampling weighted where
  the band peak lies (its evaluation episodes are drawn the same way);
* ``crossq_nominal_seed*``: CrossQ (sb3-contrib, ``agents/hyperparams/crossq.yml``) in place of
  SAC on the nominal-only variant: no target networks, batch renormalisation in the critic,
  the actor every third step (issue 20's and issue 23's candidate);
* ``rplmax_residual_envelope_seed*`` and ``rplmax_adaptive_envelope_seed*``: the default run
  (across the envelope, the asymmetric critic) with the ``rplmax_residual`` policy and reward
  (``ResidualMlpPolicy``, ``reward_blades="max"``, target entropy -20), on the nominal table
  (``feedforward="lookup"``) or on the level-adaptive table (``feedforward="adaptive_lookup"``);
  "the table alone" is then that table (its zero residual);
* ``gain_envelope_seed*``: the default run with ``feedforward="gain_lookup"``: the agent's
  action is one number, the gain on the nominal table and its ceiling (the table alone is its
  action 1); ``gaineffort_envelope_seed*``: the same with ``effort_weight=1``, a cost on the
  change of the played action from cycle to cycle;
* ``rplmax_identify_envelope_seed*``: the same residual policy and reward on the identifying table
  (``feedforward="identify_lookup"``: the agent's action is ignored during its 8 probe cycles);
  "the table alone" is that table (``benchmarks/results_identify_contexts.json``);
  ``rplmaxrs1_identify_envelope_seed*`` and ``rplmaxrs03_identify_envelope_seed*``: the same with
  the residual bounded (``residual_scale=0.1`` and ``0.03``);
* ``tqc_nominal_seed*``: TQC (sb3-contrib, ``agents/hyperparams/tqc.yml``) in place of SAC on
  the nominal-only variant: distributional critics whose target drops the top quantiles
  (issue 23's other candidate).

For each model:

* runs trained across the envelope: the band peak at each context of
  ``agents.evaluation.contexts.CONTEXT_GRID`` (20 frequencies, the 3 s protocol), against that
  context's passive optimum read from ``docs/results/envelope/summary.json``, beside the table
  alone (``benchmarks/results_lookup_contexts.json``) and the same seed of the default run
  (the same ``summary.json``), not recomputed;
* every run: the band peak and its root stress at the nominal point on ``evaluate.py``'s
  48-frequency grid (and each blade's tip at the peak's frequency), against the passive
  optimum there (``docs/results/summary.json``), beside
  the same seed of the committed nominal-only run for the nominal pilots;
* every run: its training objective, the mean return on the run's own 8 evaluation episodes
  (its ``EvalCallback`` episodes, with its own reward), of the passive damper, the table
  alone, the model, and the same seed of the committed plain run (no table, the sum reward's
  training: ``docs/results/models_envelope`` or ``docs/results/models``) played there.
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


def _config(path) -> dict:
    return yaml.safe_load((Path(path).parent / "config.yml").read_text())


def _plain_dir(cfg: dict) -> Path:
    """The committed plain run of the same seed and physics: the envelope default or the nominal-only one."""
    kind = "models_envelope" if cfg["env_kwargs"].get("contexts") else "models"
    return ROOT / "docs" / "results" / kind / f"sac_seed{cfg['seed']}"


def _table_column(cfg: dict) -> str:
    """The column of ``results_lookup_contexts.json`` that is the run's table alone: the level-adaptive
    table for a residual on it, else the nominal table (the identifying table: ``_table_alone_pct``)."""
    return "adaptive_table" if cfg["env_kwargs"].get("feedforward") == "adaptive_lookup" else "nominal_table"


def _table_feedforward(cfg: dict) -> str:
    """The ``feedforward`` whose zero action is the run's table alone."""
    from damper_env.envs.feedforward import LIBRARIES

    ff = cfg["env_kwargs"].get("feedforward")
    return ff if ff == "adaptive_lookup" or ff in LIBRARIES else "lookup"


def _table_alone_pct(cfg: dict, lookup: list, identify: dict, ctx: dict) -> float:
    """The run's table alone at ``ctx``, against that context's passive optimum (``identify``: each
    identifying table's contexts in ``benchmarks/identify_contexts.py``'s results)."""
    from agents.evaluation.context_report import context_entry
    from damper_env.envs.feedforward import LIBRARIES

    ff = _table_feedforward(cfg)
    if ff in LIBRARIES:
        return context_entry(identify[ff], ctx)["vs_passive_optimum_pct"]
    return context_entry(lookup, ctx)[_table_column(cfg)]["vs_passive_optimum_pct"]


def _context_peak(args) -> tuple[str, int, float]:
    from agents.evaluation import EvalSettings
    from agents.evaluation.contexts import CONTEXT_GRID, context_frequency_grid
    from agents.evaluation.models import evaluate_model

    path, c = args
    f, b = context_frequency_grid()
    return path, c, evaluate_model(path, f, b, EvalSettings(), "m", context=CONTEXT_GRID[c][0]).band_peak


def _nominal_peak(path: str) -> tuple[str, float, float, float, list]:
    from agents.evaluation import EvalSettings
    from agents.evaluation.models import evaluate_model
    from agents.evaluation.protocol import frequency_grid

    nominal = {"excitation_amplitude": 120.0, "friction_coefficient": 0.3, "contact_stiffness": 1e8}
    f, b = frequency_grid()
    fr = evaluate_model(path, f, b, EvalSettings(), "m",
                        context=nominal if _config(path)["env_kwargs"].get("contexts") else None)
    return path, fr.band_peak, fr.peak_frequency, fr.band_peak_stress, fr.tip_amplitude_lr[fr.peak_index].tolist()


def _returns(path: str) -> tuple[str, dict]:
    """Mean returns on the run's evaluation episodes, with its reward: passive, the table, the model, the plain run."""
    import torch
    from stable_baselines3 import SAC
    from stable_baselines3.common.evaluation import evaluate_policy

    from agents import training
    from agents.policies import ConstantPolicy
    from agents.training.baseline import passive_eval_return
    from damper_env.envs.feedforward import RESIDUAL_KWARGS

    torch.set_num_threads(1)
    cfg = _config(path)
    kw, env_id, seed = cfg["env_kwargs"], cfg["env_id"], cfg["seed"] + training.EVAL_SEED_OFFSET
    plain = {k: v for k, v in kw.items() if k not in RESIDUAL_KWARGS}

    def venv(kwargs):
        return training.make_envs(2, seed, kwargs, "native", evaluation=True, env_id=env_id)[0]

    def mean_return(policy, kwargs) -> float:
        return float(evaluate_policy(policy, venv(kwargs), n_eval_episodes=8, deterministic=True, warn=False)[0])

    zero = ConstantPolicy(np.zeros(venv(plain).action_space.shape[0]))
    return path, {"passive": passive_eval_return(env_id, plain, venv(plain), 8),
                  "table": mean_return(zero, {**plain, "feedforward": _table_feedforward(cfg)}),
                  "model": mean_return(training.algo_class(cfg["algo"]).load(path, device="cpu"), kw),
                  "plain_run": mean_return(SAC.load(str(_plain_dir(cfg) / "model.zip"), device="cpu"), plain)}


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=(__doc__ or "").strip().splitlines()[0])
    ap.add_argument("--runs", default=str(ROOT / "docs" / "results" / "learning_pilots"))
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "results_learning_pilots.json"))
    ap.add_argument("--workers", type=int, default=2)
    args = ap.parse_args(argv)
    from agents.evaluation.context_report import context_entry
    from agents.evaluation.contexts import CONTEXT_GRID

    t0 = time.time()
    paths = [str(p) for p in sorted(Path(args.runs).glob("*/model.zip"))]
    if not paths:
        raise SystemExit(f"error: no */model.zip under --runs {args.runs}")
    envelope = json.loads(ENVELOPE.read_text())["contexts"]
    lookup = json.loads(LOOKUP_CONTEXTS.read_text())["contexts"]
    from identify_contexts import results_path

    from damper_env.envs.feedforward import LIBRARIES

    identify = {ff: json.loads(results_path(ff).read_text())["contexts"] for ff in LIBRARIES if results_path(ff).exists()}
    nominal_rows = {c["name"]: c for c in json.loads(NOMINAL.read_text())["controllers"]}
    nominal_ref = nominal_rows["passive_optimum"]["band_peak_tip_amplitude_m"]
    ctx_runs = [p for p in paths if _config(p)["env_kwargs"].get("contexts")]
    with ProcessPoolExecutor(args.workers) as ex:
        ctx = list(ex.map(_context_peak, [(p, c) for p in ctx_runs for c in range(len(CONTEXT_GRID))]))
        nom = list(ex.map(_nominal_peak, paths))
        ret = list(ex.map(_returns, paths))
    out = {"nominal_passive_optimum_band_peak_m": nominal_ref, "runs": {}}
    for p in paths:
        cfg = _config(p)
        label = Path(p).parent.name
        r = {"pilot": label.rsplit("_seed", 1)[0], "seed": cfg["seed"], "env_kwargs": cfg["env_kwargs"],
             "timesteps": cfg["timesteps_done"], "wall_time_s": cfg["wall_time_s"],
             "plain_run": str(_plain_dir(cfg).relative_to(ROOT))}
        _, peak, pf, stress, lr = next(x for x in nom if x[0] == p)
        r["nominal_grid"] = {"band_peak_m": peak, "peak_frequency_hz": pf, "band_peak_root_stress_pa": stress,
                             "tips_at_the_peak_lr_m": lr,
                             "vs_passive_optimum_pct": 100.0 * (peak / nominal_ref - 1.0)}
        if p not in ctx_runs:
            r["nominal_grid"]["plain_run_pct"] = nominal_rows[f"sac_seed{cfg['seed']}"]["vs_passive_optimum_pct"]
        r["returns"] = next(x for x in ret if x[0] == p)[1]
        if p in ctx_runs:
            rows = []
            for c, (cx, split) in enumerate(CONTEXT_GRID):
                peak = next(x for x in ctx if x[0] == p and x[1] == c)[2]
                e = context_entry(envelope, cx)
                same_seed = {x["name"]: x for x in e["rows"]}[f"sac_seed{cfg['seed']}"]
                rows.append({"context": cx, "split": split, "band_peak_m": peak,
                             "vs_passive_optimum_pct": 100.0 * (peak / e["passive_optimum_band_peak_m"] - 1.0),
                             "table_alone_pct": _table_alone_pct(cfg, lookup, identify, cx),
                             "default_same_seed_pct": same_seed["vs_passive_optimum_pct"]})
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
