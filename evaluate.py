"""Evaluate trained agents against the passive optimum, the scheduled oracle and classical laws.

    python evaluate.py                      # newest trained models under logs/ vs all baselines
                                            # (each run's final model and its best evaluated checkpoint)
    python evaluate.py --models logs/sac/*/model.zip --out results/
    python evaluate.py --quick              # small grid and short runs (smoke test)

Metric: the steady-state tip amplitude (larger blade, half the peak-to-peak of the
absolute tip displacement ``info["tip_displacement"]`` over the last second of a 3 s run
started from the passive steady state) and the root bending stress amplitude, at each
frequency of a grid across the band (0.2 Hz, 0.1 Hz through the resonance, plus
out-of-band points never drawn in training). The band peak is the largest in-band
amplitude; ``vs_passive_optimum_pct`` is its change against the best of nine passive
masses over 0.1-0.5 kg (negative is better).

Every model is evaluated in the physics it was trained in (its run's env_kwargs), and the
baselines are computed in that same physics; models trained in different physics are
refused together (evaluate them in separate calls). A run's ``vecnormalize.pkl`` is
loaded where it exists. Groups of seeds get the interquartile mean (IQM) with a 95 %
bootstrap CI, the per-seed values and the worst seed; ``untrained_sac`` is the SAC
group's initial (untrained) policy for the same seeds and config.

Models are pickles: load only files you trust.

Writes to ``--out`` (default ``results/``): ``summary.json``, ``summary.csv``,
``frequency_response.csv`` and PNG plots (frequency responses, band peaks, time
histories and hysteresis loops at resonance, and the seed paper's figures 16-21).
"""

from __future__ import annotations

import argparse
import csv
import dataclasses
import json
import math
import sys
import time
from pathlib import Path

import numpy as np

from agents.model_eval import (  # noqa: E402  (light: no torch at import)
    ALGOS,
    PHYSICS_KEYS,
    PROTOCOL_KEYS,
    EvalError,
    _check_spaces,
    _complete,
    _config_key,
    _load_config,
    _resolve_model_path,
    _run_dir,
    _seed,
    _untrained_sac,
    agent_kwargs,
    check_model_file,
    find_models,
    load_model,
    physics_identity,
    physics_kwargs,
)

__all__ = ["main", "find_models", "load_model", "iqm_summary", "ALGOS", "PHYSICS_KEYS", "PROTOCOL_KEYS",
           "EvalError", "agent_kwargs", "physics_kwargs", "physics_identity", "check_model_file", "_check_spaces",
           "_complete", "_config_key", "_load_config", "_resolve_model_path", "_run_dir", "_seed", "_untrained_sac"]


def iqm_summary(values, seed: int = 0) -> dict:
    """Interquartile mean, its 95 % bootstrap CI (``scipy.stats.bootstrap``, percentile, 10^4
    resamples; one task, so the stratified bootstrap is the plain one), the worst value."""
    from scipy import stats

    x = np.asarray(values, float)
    iqm = lambda v, axis=-1: stats.trim_mean(v, 0.25, axis=axis)  # noqa: E731
    out = {"iqm": float(iqm(x)), "ci95": [float(x.min()), float(x.max())], "worst": float(x.max()),
           "n": int(x.size)}
    if x.size >= 3 and np.ptp(x) > 0:
        res = stats.bootstrap((x,), iqm, confidence_level=0.95, n_resamples=10_000, method="percentile",
                              random_state=seed)
        out["ci95"] = [float(res.confidence_interval.low), float(res.confidence_interval.high)]
    return out


def _power_at_peak(fr) -> float:
    """Mean power of the actuator's load on the system at the band peak's frequency, W
    (work per cycle times frequency; negative: the device absorbs energy)."""
    return float(fr.actuator_work_per_cycle[fr.peak_index] * fr.peak_frequency)


def _row(fr, ref_peak, ref_ms=None, dissipative=False, **extra):
    ms = float(np.mean(fr.tip_amplitude[fr.in_band] ** 2))
    return {
        "name": fr.name,
        "band_peak_tip_amplitude_m": fr.band_peak,
        "vs_passive_optimum_pct": 100.0 * (fr.band_peak / ref_peak - 1.0),
        "band_peak_root_stress_pa": fr.band_peak_stress,
        "peak_frequency_hz": fr.peak_frequency,
        "band_rms_tip_amplitude_m": ms**0.5,
        "band_mean_square_vs_passive_optimum_pct": None if ref_ms is None else 100.0 * (ms / ref_ms - 1.0),
        "actuator_work_per_cycle_at_peak_j": float(fr.actuator_work_per_cycle[fr.peak_index]),
        "friction_energy_per_cycle_at_peak_j": float(fr.friction_energy_per_cycle[fr.peak_index].sum()),
        "actuator_power_at_peak_w": _power_at_peak(fr),
        "dissipative": bool(dissipative),
        **extra,
        "params": fr.params,
    }


def _group_row(name, frs, ref, ref_ms, stress_ref, dissipative=False):
    peaks = np.array([fr.band_peak for fr in frs])
    pct = 100.0 * (peaks / ref - 1.0)
    ms_pct = np.array([100.0 * (np.mean(fr.tip_amplitude[fr.in_band] ** 2) / ref_ms - 1.0) for fr in frs])
    stress_pct = np.array([100.0 * (fr.band_peak_stress / stress_ref - 1.0) for fr in frs])
    s = iqm_summary(pct)
    mean = float(peaks.mean())
    return {
        "name": name,
        "band_peak_tip_amplitude_m": mean,
        "vs_passive_optimum_pct": 100.0 * (mean / ref - 1.0),
        "vs_passive_optimum_pct_iqm": s["iqm"],
        "vs_passive_optimum_pct_ci95": s["ci95"],
        "vs_passive_optimum_pct_per_seed": pct.tolist(),
        "vs_passive_optimum_pct_worst": s["worst"],
        "root_stress_vs_passive_optimum_pct_iqm": iqm_summary(stress_pct)["iqm"],
        "band_peak_std_m": float(peaks.std(ddof=1)) if len(peaks) > 1 else 0.0,
        "vs_passive_optimum_pct_std": float(100.0 * peaks.std(ddof=1) / ref) if len(peaks) > 1 else 0.0,
        "band_peak_min_m": float(peaks.min()),
        "band_peak_max_m": float(peaks.max()),
        "n_models": len(frs),
        "band_mean_square_vs_passive_optimum_pct": float(ms_pct.mean()),
        "band_mean_square_vs_passive_optimum_pct_std": float(ms_pct.std(ddof=1)) if len(frs) > 1 else 0.0,
        "band_peak_root_stress_pa": float(np.mean([fr.band_peak_stress for fr in frs])),
        "actuator_work_per_cycle_at_peak_j": float(np.mean([fr.actuator_work_per_cycle[fr.peak_index] for fr in frs])),
        "actuator_power_at_peak_w": float(np.mean([_power_at_peak(fr) for fr in frs])),
        "dissipative": bool(dissipative),
        "params": {"models": [fr.params.get("model") for fr in frs], "seeds": [fr.params.get("seed") for fr in frs]},
    }


from damper_env import CYCLE_ENV_ID  # noqa: E402
from damper_env import ENV_ID as ENV_1MS  # noqa: E402


def _mode_label(physics: dict) -> str:
    return f"actuation={physics.get('actuation', 'semi-active')}"


def _read_other_summary(path) -> tuple:
    """(label, rows) of another evaluation's summary.json, for the Pareto plot."""
    p = Path(path)
    try:
        data = json.loads(p.read_text())
        rows = data["controllers"]
        physics = data.get("env_kwargs") or {}
    except (OSError, ValueError, KeyError, TypeError) as err:
        raise EvalError(f"--pareto-with {path}: not a readable evaluate.py summary.json ({err})") from None
    return _mode_label(physics), rows


def _default_env_id() -> str:
    from agents.training import DEFAULT_ENV_ID

    return DEFAULT_ENV_ID


def _short(env_id) -> str:
    """Group-name suffix of an env that is not train.py's default: '1ms' or 'cycle'."""
    env_id = env_id or ENV_1MS
    return {ENV_1MS: "1ms", CYCLE_ENV_ID: "cycle"}.get(env_id, env_id.rsplit("/", 1)[-1])


def _run(tasks, args) -> dict:
    """Run the design tasks; {label: FrequencyResponse}. Any failure stops with its error."""
    from agents.model_eval import run_design

    if args.workers == 1 and args.ray_address is None:
        from tqdm import tqdm

        out = {}
        for label, kw in tqdm(tasks, desc="evaluating", unit="design"):
            out[label] = run_design(**kw)
        return out
    from agents.parallel import run_tasks

    if args.ray_address is None:
        from agents.parallel import init_local

        init_local(args.workers, log_to_driver=False)
    try:
        res = run_tasks(run_design, [kw for _, kw in tasks], address=args.ray_address, labels=[lb for lb, _ in tasks],
                        verbose=False)
    finally:
        if args.ray_address is None:
            import ray

            ray.shutdown()
    bad = [r for r in res if r.status != "ok"]
    if bad:
        raise SystemExit("error: " + "; ".join(f"{r.label} {r.status}: {(r.error or '').strip().splitlines()[-1:]}"
                                               for r in bad))
    return {r.label: r.value for r in res}


def _scheduled_candidates(physics, quick: bool) -> list:
    """The synchronous law's documented tuning candidates (``agents.tuning.search_space``);
    with ``quick``, every 9th of them."""
    from agents.tuning import search_space

    cands = search_space(physics)["synchronous_modulation"]
    return cands[::9] if quick else cands


def main(argv=None):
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
    ap.add_argument("--workers", type=int, default=1,
                    help="evaluate designs in parallel as Ray tasks on an embedded local instance with this many CPUs "
                         "(default: %(default)s = in process, no Ray)")
    ap.add_argument("--ray-address", default=None, metavar="ADDR",
                    help="run the evaluations as Ray tasks on an existing cluster (e.g. HEAD:6379 or auto)")
    args = ap.parse_args(argv)
    if args.workers < 1:
        raise EvalError(f"--workers={args.workers} must be >= 1")

    t0 = time.time()
    for flag, v in (("--duration", args.duration), ("--window", args.window)):
        if v is not None and not (math.isfinite(v) and 0.0 < v <= 600.0):
            raise EvalError(f"{flag}={v!r} must be a number of seconds in (0, 600]")
    if args.duration is not None and args.window is not None and args.window > args.duration:
        raise EvalError(f"--window={args.window} must not exceed --duration={args.duration}")
    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise EvalError(f"--out {out} exists and is not a folder")
    # ---- everything the user gave is checked before anything long runs
    from agents.training import ConfigError, parse_kv

    try:
        cli_kwargs = parse_kv(args.env_kwargs, "--env-kwargs")
    except ConfigError as err:
        raise EvalError(str(err)) from None
    if args.models is not None:
        model_paths = [_resolve_model_path(Path(p)) for p in args.models]
        if not model_paths:
            raise EvalError("--models was given with no paths")
    else:
        model_paths = find_models(Path(args.log_dir))
        if not model_paths:
            print(f"no complete trained runs under {args.log_dir}/ (train one with `python train.py --algo sac`, or "
                  "pass --models); evaluating the baselines only")
    configs = [check_model_file(p) for p in model_paths]
    others = [_read_other_summary(p) for p in args.pareto_with]

    import torch

    torch.set_num_threads(1)

    from agents.controllers import CLASSICAL_LAWS, ConstantLoad, PolicyController
    from agents.evaluation import PASSIVE_MASSES, EvalSettings, combine_oracle, frequency_grid, oracle_loads
    from agents.tuning import load_tuned, tuned_env_kwargs, tuned_path_for

    loaded = []
    for path, cfg in zip(model_paths, configs):
        model, algo, cfg, norm = load_model(path, cfg)
        _check_spaces(path, model, cfg.get("env_kwargs") or {}, cfg.get("env_id"))
        loaded.append((path, model, algo, cfg, norm))
    # ---- one physics for the agents and their baselines
    physics = physics_kwargs(cli_kwargs)
    if loaded:
        ids = {}
        for path, _, _, cfg, _ in loaded:
            kw = physics_kwargs(cfg.get("env_kwargs") or {})
            ids.setdefault(physics_identity(kw), (kw, []))[1].append(str(path))
        if len(ids) > 1:
            lines = "; ".join(f"{kw or 'default physics'}: {', '.join(ps)}" for kw, ps in ids.values())
            raise EvalError("the models were trained in different physics, and baselines are computed in the agents' "
                            f"own physics; evaluate each physics in its own call with --models. Groups: {lines}")
        agent_physics = next(iter(ids.values()))[0]
        if cli_kwargs and physics_identity(physics) != physics_identity(agent_physics):
            raise EvalError(f"--env-kwargs {cli_kwargs!r} differ from the physics the models were trained in "
                            f"({agent_physics or 'default'}); drop --env-kwargs to evaluate in the models' physics")
        physics = agent_physics
    else:
        physics_identity(physics)  # validates
    if set(cli_kwargs) - set(PHYSICS_KEYS):
        raise EvalError(f"--env-kwargs: only the physics arguments {list(PHYSICS_KEYS)} apply to baselines; got "
                        f"{sorted(set(cli_kwargs) - set(PHYSICS_KEYS))}")

    out.mkdir(parents=True, exist_ok=True)
    settings = EvalSettings.quick_settings() if args.quick else EvalSettings()
    if args.duration is not None or args.window is not None:
        settings = dataclasses.replace(settings, duration=args.duration or settings.duration,
                                       window=args.window or settings.window)
    from agents.evaluation import scenario_for

    freqs, in_band = frequency_grid(scenario_for(physics).band, quick=args.quick)
    masses = (0.1, 0.2, 0.3, 0.5) if args.quick else PASSIVE_MASSES
    loads = None
    if args.quick:
        from agents.evaluation import centrifugal_load_per_kg

        loads = np.array([0.1, 0.2, 0.3, 0.5]) * centrifugal_load_per_kg(physics)
    tuned_path = tuned_path_for(physics)
    tuned = load_tuned(tuned_path)
    tuned_here = physics_identity(tuned_env_kwargs(tuned_path)) == physics_identity(physics)
    if not tuned_here:
        print(f"warning: the classical laws in {tuned_path.name} were tuned in other physics "
              f"({tuned_env_kwargs(tuned_path) or 'default'}); their rows are marked tuned_in_this_physics=false "
              "(re-tune with python -m agents.tuning)")
    else:
        print(f"classical laws tuned in this physics: {tuned_path.name}")
    default_env = _default_env_id()
    sac_runs = [(p, cfg) for p, _, algo, cfg, _ in loaded if algo == "sac" and p.name == "model.zip"]
    untrained = [] if args.no_untrained else sac_runs
    if loads is None:
        loads = oracle_loads(physics)
    # ---- every design is an independent task: in process, or over Ray (--workers / --ray-address)
    tasks = []  # (label, kwargs of agents.model_eval.run_design)
    common = {"freqs": freqs, "in_band": in_band, "settings": settings}
    for m in masses:
        tasks.append((f"passive:{m}", {"kind": "passive", "mass": float(m), "env_kwargs": physics, **common}))
    for i, L in enumerate(loads):
        tasks.append((f"oracle:{i}", {"kind": "controller", "ctrl": ConstantLoad(float(L)), "env_kwargs": physics,
                                      **common}))
    for name, p in tuned.items():
        tasks.append((f"law:{name}", {"kind": "controller", "ctrl": CLASSICAL_LAWS[name](**p), "env_kwargs": physics,
                                      **common}))
    agent_meta = []
    for path, _, algo, cfg, _ in loaded:
        seed = cfg.get("seed")
        group = algo if (cfg.get("env_id") or ENV_1MS) == default_env else f"{algo}_{_short(cfg.get('env_id'))}"
        name = f"{group}_seed{seed}" if seed is not None else f"{group}_{path.parent.name}"
        if path.name == "best_model.zip":
            name += "_best"
            group = f"{group}_best"
        elif path.name != "model.zip":
            name += f"_{path.stem}"
            group = f"{group}_{path.stem}"
        agent_meta.append(group)
        tasks.append((f"model:{name}", {"kind": "model", "path": str(path), "name": name, **common}))
    for path, cfg in untrained:
        seed = cfg.get("seed")
        base = "untrained_sac" if (cfg.get("env_id") or ENV_1MS) == default_env else \
            f"untrained_sac_{_short(cfg.get('env_id'))}"
        agent_meta.append(base)
        tasks.append((f"model:{base}_seed{seed}", {"kind": "model", "path": str(path), "name": f"{base}_seed{seed}",
                                                  "untrained": True, **common}))
    sched = [] if args.no_scheduled_synchronous else _scheduled_candidates(physics, args.quick)
    for i, p in enumerate(sched):
        tasks.append((f"sched:{i}", {"kind": "controller", "ctrl": CLASSICAL_LAWS["synchronous_modulation"](**p),
                                     "env_kwargs": physics, **common}))
    results = _run(tasks, args)
    sweep = [results[f"passive:{m}"] for m in masses]
    best = min(sweep, key=lambda r: r.band_peak)
    ref = best.band_peak
    oracle = combine_oracle([results[f"oracle:{i}"] for i in range(len(loads))], loads, freqs, in_band)
    laws = {}
    for name in tuned:
        laws[name] = results[f"law:{name}"]
        laws[name].params = dict(laws[name].params, tuned_in_this_physics=bool(tuned_here))
    if sched:
        from agents.evaluation import combine_per_frequency

        sfr, _ = combine_per_frequency([results[f"sched:{i}"] for i in range(len(sched))], freqs, in_band,
                                       "scheduled_synchronous", sched)
        laws["scheduled_synchronous"] = sfr
    agent_frs = [results[label] for label, kw in tasks if kw["kind"] == "model"]
    agents = list(zip(agent_meta, agent_frs))

    ref_ms = float(np.mean(best.tip_amplitude[best.in_band] ** 2))
    # dissipative: the design cannot do positive work on the blades (the passive dampers, and
    # every actuated design when the physics is actuation="dissipative")
    diss = physics.get("actuation") == "dissipative"
    rows = [_row(best, ref, ref_ms, True, damper_mass_kg=best.params["damper_mass_kg"]) | {"name": "passive_optimum"}]
    rows += [_row(fr, ref, ref_ms, True) for fr in sweep]
    rows.append(_row(oracle, ref, ref_ms, diss))
    rows += [_row(fr, ref, ref_ms, diss) for fr in laws.values()]
    for group in dict.fromkeys(a for a, _ in agents):
        frs = [fr for a, fr in agents if a == group]
        rows += [_row(fr, ref, ref_ms, diss) for fr in frs]
        rows.append(_group_row(group, frs, ref, ref_ms, best.band_peak_stress, diss))
    groups = [{"name": r["name"], "n_seeds": r["n_models"], "iqm_vs_passive_optimum_pct": r["vs_passive_optimum_pct_iqm"],
               "ci95_vs_passive_optimum_pct": r["vs_passive_optimum_pct_ci95"],
               "worst_vs_passive_optimum_pct": r["vs_passive_optimum_pct_worst"],
               "per_seed_vs_passive_optimum_pct": r["vs_passive_optimum_pct_per_seed"],
               "seeds": r["params"]["seeds"]}
              for r in rows if "n_models" in r]
    summary = {
        "env_id": "damper_env/SemiActiveDamper-v0",
        "settings": {"duration_s": settings.duration, "window_s": settings.window, "quick": settings.quick,
                     "frequencies_hz": freqs.tolist(), "in_band": in_band.tolist(),
                     "metric": "half peak-to-peak of the absolute tip displacement, larger blade"},
        "env_kwargs": physics,
        "controllers": rows,
        "groups": groups,
        "wall_time_s": round(time.time() - t0, 1),
    }
    (out / "summary.json").write_text(json.dumps(summary, indent=1, default=float))
    keys = ["name", "band_peak_tip_amplitude_m", "vs_passive_optimum_pct", "vs_passive_optimum_pct_iqm",
            "band_peak_root_stress_pa", "peak_frequency_hz", "band_rms_tip_amplitude_m",
            "band_mean_square_vs_passive_optimum_pct", "actuator_work_per_cycle_at_peak_j",
            "friction_energy_per_cycle_at_peak_j", "actuator_power_at_peak_w", "dissipative", "band_peak_std_m",
            "n_models"]
    with open(out / "summary.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=keys, extrasaction="ignore")
        w.writeheader()
        for r in rows:
            w.writerow(r)
    all_fr = [best] + sweep + [oracle] + list(laws.values()) + [fr for _, fr in agents]
    with open(out / "frequency_response.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["name", "frequency_hz", "in_band", "tip_amplitude_m", "tip_left_m", "tip_right_m",
                    "root_stress_pa", "friction_energy_left_j_per_cycle", "friction_energy_right_j_per_cycle",
                    "mean_radial_load_n"])
        for fr in all_fr[1:]:
            for i, f in enumerate(fr.frequencies):
                w.writerow([fr.name, f, bool(fr.in_band[i]), fr.tip_amplitude[i], *fr.tip_amplitude_lr[i],
                            fr.root_stress[i], *fr.friction_energy_per_cycle[i], fr.mean_radial_load[i]])
    print(markdown_table(rows))
    if not args.no_plots:
        from agents import plots

        fixed = {k: v for k, v in laws.items() if k in tuned}
        best_law = min(fixed.values(), key=lambda r: r.band_peak) if fixed else None
        # the time histories replay a 1 ms agent in the 1 ms env
        trained = [fr for g, fr in agents if not g.startswith("untrained") and fr.params.get("env_id") == ENV_1MS]
        best_agent = min(trained, key=lambda r: r.band_peak, default=None)
        agent_ctrl = None
        if best_agent is not None:
            model, _, cfg, norm = load_model(Path(best_agent.params["model"]))
            agent_ctrl = (PolicyController(model, best_agent.name, norm), agent_kwargs(cfg.get("env_kwargs") or {}))
        plots.make_all(out, settings, best, sweep, oracle, laws, [fr for _, fr in agents], rows,
                       best_law, tuned, agent_ctrl, env_kwargs=physics)
        plots.pareto_plot(out / "pareto.png", [(_mode_label(physics), rows)] + others)
    print(f"wrote {out}/summary.json, summary.csv, frequency_response.csv"
          + ("" if args.no_plots else " and PNG plots") + f" in {time.time() - t0:.0f} s")
    return summary


def markdown_table(rows) -> str:
    lines = ["| controller | band-peak tip amplitude (mm) | vs passive optimum | band mean square vs passive optimum "
             "| root stress (MPa) | peak at (Hz) | friction / actuator work per cycle at the peak (mJ) "
             "| actuator power at the peak (W) | dissipative |",
             "|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        amp = f"{r['band_peak_tip_amplitude_m'] * 1e3:.3f}"
        pct = f"{r['vs_passive_optimum_pct']:+.1f} %"
        msp = r.get("band_mean_square_vs_passive_optimum_pct")
        ms = "-" if msp is None else f"{msp:+.1f} %"
        if r.get("n_models", 0) > 1:
            amp += f" ± {r['band_peak_std_m'] * 1e3:.3f}"
            lo, hi = r["vs_passive_optimum_pct_ci95"]
            pct = (f"IQM {r['vs_passive_optimum_pct_iqm']:+.1f} % [{lo:+.1f}, {hi:+.1f}], worst "
                   f"{r['vs_passive_optimum_pct_worst']:+.1f} %")
            ms += f" ± {r['band_mean_square_vs_passive_optimum_pct_std']:.1f}"
        power = f"{r['actuator_power_at_peak_w']:+.1f}" if "actuator_power_at_peak_w" in r else "-"
        diss = "yes" if r.get("dissipative") else "no"
        if "peak_frequency_hz" in r:
            work = (f"{r['friction_energy_per_cycle_at_peak_j'] * 1e3:.0f} / "
                    f"{r['actuator_work_per_cycle_at_peak_j'] * 1e3:+.0f}")
            lines.append(f"| {r['name']} | {amp} | {pct} | {ms} | {r['band_peak_root_stress_pa'] / 1e6:.1f} | "
                         f"{r['peak_frequency_hz']:.2f} | {work} | {power} | {diss} |")
        else:
            work = (f"- / {r['actuator_work_per_cycle_at_peak_j'] * 1e3:+.0f}"
                    if "actuator_work_per_cycle_at_peak_j" in r else "-")
            lines.append(f"| {r['name']} | {amp} | {pct} | {ms} | {r['band_peak_root_stress_pa'] / 1e6:.1f} | - | "
                         f"{work} | {power} | {diss} |")
    return "\n".join(lines)


if __name__ == "__main__":
    sys.exit(0 if main() else 1)
