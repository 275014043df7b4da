"""Evaluate trained agents against the passive optimum, the scheduled oracle and classical laws.

    python evaluate.py                      # newest trained models under logs/ vs all baselines
                                            # (each run's final model and its best evaluated checkpoint)
    python evaluate.py --models logs/sac/*/model.zip --out results/
    python evaluate.py --quick              # small grid and short runs (smoke test)
    python evaluate.py --contexts envelope  # every design at each context of a grid (issue 18)

Metric: the steady-state tip amplitude (larger blade, half the peak-to-peak of the
absolute tip displacement ``info["tip_displacement"]`` over the last second of a 3 s run
started from the passive steady state) and the root bending stress amplitude, at each
frequency of a grid across the band (0.2 Hz, 0.1 Hz through the resonance, plus
out-of-band points never drawn in training). The band peak is the largest in-band
amplitude; ``vs_passive_optimum_pct`` is its change against the best of nine passive
masses over 0.1-0.5 kg (negative is better).

The two per-frequency oracles (the scheduled passive oracle's 23 constant loads, the
scheduled synchronous oracle's 432 candidates of the synchronous law) are ranked by
harmonic balance first (``agents.evaluation.screen``), and only the best 3 and 5 per
frequency are marched in time: the rows are time marches, the HBM only chooses what to
march (``--no-screen`` marches every candidate). The ``optimal_periodic_schedule`` row is
an oracle: at each frequency the (mean, 1x, 2x) load schedule found by optimisation over
HBM solutions (``agents/optimal_schedules.json``, built by ``python -m
agents.schedule_oracle``), played open loop in ``SemiActiveDamperCycle-v0`` and marched in
time like every other row. The ``optimal_schedule_table`` row is not an oracle: a lookup
table of the same search at frequencies disjoint from the grid
(``damper_env/envs/data/lookup_schedules.json``, ``python -m agents.schedule_oracle --lookup``), played at
the frequency each observation reports, interpolated linearly
(``agents.policies.ScheduleTablePolicy``).

Every model is evaluated in the physics it was trained in (its run's env_kwargs), and the
baselines are computed in that same physics; models trained in different physics are
refused together (evaluate them in separate calls). A run's ``vecnormalize.pkl`` is
loaded where it exists. Groups of seeds get the interquartile mean (IQM) with a 95 %
bootstrap CI, the per-seed values and the worst seed; ``untrained_sac`` is the SAC
group's initial (untrained) policy for the same seeds and config.

Models are pickles: load only files you trust.

With ``--contexts envelope`` (the grid ``agents.evaluation.contexts.CONTEXT_GRID``) or
``--contexts FILE.json`` (a JSON list of context dicts, each optionally with "split":
"nominal", "interpolation" or "extrapolation"), every design is evaluated at each context
instead: the per-context passive optimum (HBM screen of 0.025-0.8 kg, checked in time), the
best fixed passive design for the envelope, the tuned laws, the scheduled oracle and the
models with their run's ``contexts`` replaced by the context's values; it writes
``summary.json``, ``contexts.csv``, ``contexts_frequency_response.csv`` and ``contexts.png``.

Writes to ``--out`` (default ``results/``): ``summary.json``, ``summary.csv``,
``frequency_response.csv`` and PNG plots (frequency responses, band peaks, time
histories and hysteresis loops at resonance, and the seed paper's figures 16-21).
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import sys
import time
from pathlib import Path

from agents.evaluation.models import (  # light: no torch at import
    EvalError,
    agent_kwargs,
    check_model,
    check_model_file,
    common_physics,
    find_models,
    load_model,
    resolve_model_path,
)
from agents.evaluation.report import (  # iqm_summary: public here (benchmarks/variants.py)
    iqm_summary,
    markdown_table,
)
from damper_env import ENV_ID

__all__ = ["main", "build_parser", "evaluate", "iqm_summary", "markdown_table"]


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--models", nargs="*", default=None,
                    help="model .zip files or run folders (default: the newest complete batch per algorithm under --log-dir)")
    ap.add_argument("--log-dir", default="logs", help="where to look for runs when --models is not given (default: %(default)s)")
    ap.add_argument("--out", default="results", help="output folder (default: %(default)s)")
    ap.add_argument("--env-kwargs", nargs="*", default=[], metavar="K=V",
                    help="physics of the baselines when no models are given (models bring their own; default: the default env)")
    ap.add_argument("--quick", action="store_true", help="small grid (6 frequencies) and short runs, for smoke tests")
    ap.add_argument("--duration", type=float, default=None,
                    help="run length per frequency, s (default: 3, or 0.6 with --quick)")
    ap.add_argument("--window", type=float, default=None,
                    help="steady window at the end of each run, s (default: 1, or 0.25 with --quick)")
    ap.add_argument("--no-untrained", action="store_true", help="skip the untrained_sac rows")
    ap.add_argument("--no-plots", action="store_true", help="write tables only")
    ap.add_argument("--pareto-with", nargs="*", default=[], metavar="SUMMARY",
                    help="summary.json files of other evaluations (e.g. the other actuation mode) to draw in "
                         "pareto.png beside this one")
    ap.add_argument("--no-scheduled-synchronous", action="store_true",
                    help="skip the scheduled_synchronous oracle (the synchronous law's tuning candidates, the best "
                         "chosen per frequency: the longest baseline)")
    ap.add_argument("--no-screen", action="store_true",
                    help="march every candidate of the per-frequency oracles (scheduled passive and scheduled "
                         "synchronous) in time, instead of ranking them by harmonic balance and marching the best "
                         "3 per frequency (the reference the screen is checked against; about 20 min on 1 core)")
    ap.add_argument("--workers", type=int, default=1,
                    help="evaluate designs in parallel as Ray tasks on an embedded local instance with this many CPUs "
                         "(default: %(default)s = in process, no Ray)")
    ap.add_argument("--ray-address", default=None, metavar="ADDR",
                    help="run the evaluations as Ray tasks on an existing cluster (e.g. HEAD:6379 or auto)")
    ap.add_argument("--contexts", default=None, metavar="envelope|FILE.json",
                    help="evaluate at each context of a grid instead of the nominal point: 'envelope' (the default "
                         "grid) or a JSON list of context dicts {name: value, 'split': 'nominal'|'interpolation'|"
                         "'extrapolation'}; writes summary.json, contexts.csv and contexts.png")
    return ap


# ---------------------------------------------------------------- the steps


def check_flags(args) -> None:
    """The flags that need no file: workers, durations, the output folder."""
    if args.workers < 1:
        raise EvalError(f"--workers={args.workers} must be >= 1")
    for flag, v in (("--duration", args.duration), ("--window", args.window)):
        if v is not None and not (math.isfinite(v) and 0.0 < v <= 600.0):
            raise EvalError(f"{flag}={v!r} must be a number of seconds in (0, 600]")
    if args.duration is not None and args.window is not None and args.window > args.duration:
        raise EvalError(f"--window={args.window} must not exceed --duration={args.duration}")
    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise EvalError(f"--out {out} exists and is not a folder")


def parse_env_kwargs(args) -> dict:
    from agents.training import ConfigError, parse_kv

    try:
        return parse_kv(args.env_kwargs, "--env-kwargs")
    except ConfigError as err:
        raise EvalError(str(err)) from None


def model_paths(args) -> list[Path]:
    """The model files of ``--models``, or the newest complete batch under ``--log-dir``."""
    if args.models is not None:
        paths = [resolve_model_path(Path(p)) for p in args.models]
        if not paths:
            raise EvalError("--models was given with no paths")
        return paths
    paths = find_models(Path(args.log_dir))
    if not paths:
        print(f"no complete trained runs under {args.log_dir}/ (train one with `python train.py --algo sac`, or "
              "pass --models); evaluating the baselines only")
    return paths


def load_models(paths, configs) -> list[tuple]:
    """(path, algo, config) of each model, its file and spaces checked (``check_model``; the
    models themselves are built where they run)."""
    return [(path, cfg["algo"], check_model(path, cfg)) for path, cfg in zip(paths, configs)]


def eval_settings(args):
    from agents.evaluation.protocol import EvalSettings

    settings = EvalSettings.quick_settings() if args.quick else EvalSettings()
    if args.duration is not None or args.window is not None:
        settings = dataclasses.replace(settings, duration=args.duration or settings.duration,
                                       window=args.window or settings.window)
    return settings


def make_plots(out: Path, plan, ev, rows, physics: dict, others) -> None:
    """The PNG plots; the time histories replay the best trained 1 ms agent in the 1 ms env."""
    from agents import plots
    from agents.controllers import PolicyController
    from agents.evaluation.report import mode_label

    fixed = {k: v for k, v in ev.laws.items() if k in plan.tuned}
    best_law = min(fixed.values(), key=lambda r: r.band_peak) if fixed else None
    trained = [fr for g, fr in ev.agents if not g.startswith("untrained") and fr.params.get("env_id") == ENV_ID]
    best_agent = min(trained, key=lambda r: r.band_peak, default=None)
    agent_ctrl = None
    if best_agent is not None:
        model, _, cfg, norm = load_model(Path(best_agent.params["model"]))
        agent_ctrl = (PolicyController(model, best_agent.name, norm), agent_kwargs(cfg.get("env_kwargs") or {}))
    plots.make_all(out, plan.settings, ev.best, ev.sweep, ev.oracle, ev.laws, [fr for _, fr in ev.agents], rows,
                   best_law, plan.tuned, agent_ctrl, env_kwargs=physics)
    plots.pareto_plot(out / "pareto.png", [(mode_label(physics), rows)] + others)


def evaluate_contexts(args, t0: float) -> dict:
    """The evaluation across contexts (``--contexts``): the same checks, then every design at
    each context of the grid (``agents.evaluation.contexts``)."""
    from agents.evaluation.context_report import (
        collect_contexts,
        context_plot,
        context_rows,
        context_summary,
        context_table,
        write_context_summary,
    )
    from agents.evaluation.contexts import load_contexts, plan_context_designs
    from agents.evaluation.plan import run_designs

    check_flags(args)
    cli_kwargs = parse_env_kwargs(args)
    if args.pareto_with:
        raise EvalError("--pareto-with does not apply with --contexts")
    paths = model_paths(args)
    configs = [check_model_file(p) for p in paths]
    import torch

    torch.set_num_threads(1)
    loaded = load_models(paths, configs)
    physics = common_physics(cli_kwargs, [(path, cfg) for path, _, cfg in loaded])
    points = load_contexts(args.contexts, physics)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    plan = plan_context_designs(points, physics, eval_settings(args), loaded, untrained=not args.no_untrained)
    print(f"{len(points)} contexts, fixed design {plan.fixed_mass:.4g} kg (HBM minimax); {len(plan.tasks)} "
          f"time-domain runs")
    results = run_designs(plan.tasks, args.workers, args.ray_address)
    collected = collect_contexts(plan, results)
    entries = [context_rows(plan, c, d) for c, d in enumerate(collected)]
    summary = context_summary(plan, entries, physics, round(time.time() - t0, 1), args.contexts)
    write_context_summary(out, summary, collected)
    print(context_table(summary))
    if not args.no_plots:
        context_plot(out / "contexts.png", summary)
    print(f"wrote {out}/summary.json, contexts.csv, contexts_frequency_response.csv"
          + ("" if args.no_plots else " and contexts.png") + f" in {time.time() - t0:.0f} s")
    return summary


def evaluate(args) -> dict:
    """The pipeline: check everything the user gave, plan the designs, run them, report."""
    from agents.evaluation.plan import collect, plan_designs, run_designs, split_stages, verification_tasks
    from agents.evaluation.report import read_other_summary, summary_dict, table_rows, write_summary

    t0 = time.time()
    if args.contexts is not None:
        return evaluate_contexts(args, t0)
    check_flags(args)
    cli_kwargs = parse_env_kwargs(args)
    paths = model_paths(args)
    configs = [check_model_file(p) for p in paths]
    others = [read_other_summary(p) for p in args.pareto_with]
    import torch

    torch.set_num_threads(1)
    loaded = load_models(paths, configs)
    physics = common_physics(cli_kwargs, [(path, cfg) for path, _, cfg in loaded])
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    settings = eval_settings(args)
    plan = plan_designs(physics, settings, loaded,
                        untrained=not args.no_untrained, scheduled_synchronous=not args.no_scheduled_synchronous,
                        screen=not (args.no_screen or settings.quick), optimal_schedule=not settings.quick,
                        workers=args.workers)
    timings = {}
    first, later = split_stages(plan)
    ev = collect(plan, run_designs(first, args.workers, args.ray_address,
                                   then=lambda res: verification_tasks(plan, res) + later, timings=timings))
    rows = table_rows(ev, physics)
    summary = summary_dict(plan.settings, plan.freqs, plan.in_band, physics, rows, round(time.time() - t0, 1))
    summary["task_wall_time_s"] = timings
    write_summary(out, summary, ev.responses())
    print(markdown_table(rows))
    if not args.no_plots:
        make_plots(out, plan, ev, rows, physics, others)
    print(f"wrote {out}/summary.json, summary.csv, frequency_response.csv"
          + ("" if args.no_plots else " and PNG plots") + f" in {time.time() - t0:.0f} s")
    return summary


def main(argv=None):
    """The command line: returns the summary; a user error exits 1 with ``error: <message>``."""
    args = build_parser().parse_args(argv)
    try:
        return evaluate(args)
    except EvalError as err:
        raise SystemExit(f"error: {err}") from None


if __name__ == "__main__":
    sys.exit(0 if main() else 1)
