"""Evaluate trained agents against the passive optimum, the scheduled oracle and classical laws.

    python evaluate.py                      # newest trained models under logs/ vs all baselines
                                            # (each run's final model and its best evaluated checkpoint)
    python evaluate.py --models logs/sac/*/model.zip --out results/
    python evaluate.py --quick              # small grid and short runs (smoke test)

Metric: the steady-state tip amplitude (larger blade, (max - min)/2 over the last second
of a 3 s run started from the passive steady state) and the root bending stress
amplitude, at each frequency of a grid across the band (0.2 Hz, 0.1 Hz through the
resonance, plus out-of-band points never drawn in training). The band peak is the
largest in-band amplitude; ``vs_passive_optimum_pct`` is its change against the best of
nine passive masses over 0.1-0.5 kg (negative is better).

Writes to ``--out`` (default ``results/``): ``summary.json``, ``summary.csv``,
``frequency_response.csv`` and PNG plots (frequency responses, band peaks, time
histories and hysteresis loops at resonance, and the seed paper's figures 16-21).
"""

from __future__ import annotations

import argparse
import csv
import json
import sys
import time
from pathlib import Path

import numpy as np
import yaml

from agents.controllers import CLASSICAL_LAWS, PolicyController
from agents.evaluation import (
    PASSIVE_MASSES,
    EvalSettings,
    evaluate_controller,
    frequency_grid,
    passive_sweep,
    scheduled_oracle,
)
from agents.tuning import TUNED_PATH, load_tuned

ALGOS = ("sac", "td3", "ppo")


def find_models(log_dir: Path) -> list[Path]:
    """Newest batch of runs per algorithm under ``log_dir``: the newest run and every
    other run of that algorithm with the same config apart from the seed."""
    found = []
    for algo in ALGOS:
        runs = sorted((log_dir / algo).glob("*/model.zip"), key=lambda p: p.stat().st_mtime)
        if not runs:
            continue
        newest = runs[-1]
        ref = _config_key(newest.parent)
        seeds = {}
        for r in runs:
            if _config_key(r.parent) == ref:
                seeds[_seed(r.parent)] = r  # later runs of the same seed win
        for r in sorted(seeds.values()):
            found.append(r)
            best = r.parent / "best_model" / "best_model.zip"
            if best.exists():
                found.append(best)
    return found


def _load_config(run_dir: Path) -> dict:
    p = run_dir / "config.yml"
    return yaml.safe_load(p.read_text()) if p.exists() else {}


def _config_key(run_dir: Path):
    """The effective training configuration (the YAML's env_kwargs count once, merged into env_kwargs)."""
    c = _load_config(run_dir)
    key = {k: c.get(k) for k in ("algo", "total_timesteps", "n_envs", "env_kwargs", "hyperparams")}
    if isinstance(key["hyperparams"], dict):
        key["hyperparams"] = {k: v for k, v in key["hyperparams"].items() if k != "env_kwargs"}
    return json.dumps(key, sort_keys=True, default=str)


def _seed(run_dir: Path):
    return _load_config(run_dir).get("seed")


def load_model(path: Path):
    from stable_baselines3 import PPO, SAC, TD3

    path = Path(path)
    if path.is_dir():
        path = path / "model.zip"
    if not path.exists():
        raise SystemExit(f"error: model {path} does not exist")
    run_dir = path.parent.parent if path.parent.name == "best_model" else path.parent
    cfg = _load_config(run_dir)
    algo = cfg.get("algo") or next((a for a in ALGOS if a in str(path).lower()), None)
    if algo is None:
        raise SystemExit(f"error: cannot tell the algorithm of {path}; it needs a config.yml beside it")
    cls = {"sac": SAC, "td3": TD3, "ppo": PPO}[algo]
    return cls.load(str(path), device="cpu"), algo, cfg


def _row(fr, ref_peak, ref_ms=None, **extra):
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
        **extra,
        "params": fr.params,
    }


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--models", nargs="*", default=None, help="model .zip files or run folders (default: newest under --log-dir)")
    ap.add_argument("--log-dir", default="logs")
    ap.add_argument("--out", default="results")
    ap.add_argument("--quick", action="store_true", help="small grid and short runs, for smoke tests")
    ap.add_argument("--no-plots", action="store_true")
    args = ap.parse_args(argv)

    import torch

    torch.set_num_threads(1)
    from tqdm import tqdm

    t0 = time.time()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    settings = EvalSettings.quick_settings() if args.quick else EvalSettings()
    freqs, in_band = frequency_grid(quick=args.quick)
    masses = (0.1, 0.2, 0.3, 0.5) if args.quick else PASSIVE_MASSES
    loads = None
    if args.quick:
        loads = np.array([0.1, 0.2, 0.3, 0.5]) * (2 * np.pi * 50) ** 2 * 0.4
    model_paths = [Path(p) for p in args.models] if args.models is not None else find_models(Path(args.log_dir))
    tuned = load_tuned(TUNED_PATH)
    n_oracle = len(loads) if loads is not None else 23
    total = len(masses) + n_oracle + len(tuned) + len(model_paths)
    bar = tqdm(total=total, desc="evaluating", unit="design")

    sweep, best = passive_sweep(freqs, in_band, settings, masses, progress=lambda: bar.update(1))
    ref = best.band_peak
    oracle, _ = scheduled_oracle(freqs, in_band, settings, loads, progress=lambda: bar.update(1))
    laws = {}
    for name, p in tuned.items():
        laws[name] = evaluate_controller(CLASSICAL_LAWS[name](**p), freqs, in_band, settings)
        bar.update(1)
    agents = []
    for path in model_paths:
        model, algo, cfg = load_model(path)
        seed = cfg.get("seed")
        name = f"{algo}_seed{seed}" if seed is not None else f"{algo}_{path.parent.name}"
        group = algo
        if path.name == "best_model.zip":
            name += "_best"
            group = f"{algo}_best"
        elif path.name != "model.zip":
            name += f"_{path.stem}"
            group = f"{algo}_{path.stem}"
        env_kwargs = cfg.get("env_kwargs") or {}
        fr = evaluate_controller(PolicyController(model, name), freqs, in_band, settings, env_kwargs)
        fr.params = {"model": str(path), "algo": algo, "seed": seed}
        agents.append((group, fr))
        bar.update(1)
    bar.close()

    ref_ms = float(np.mean(best.tip_amplitude[best.in_band] ** 2))
    rows = [_row(best, ref, ref_ms, damper_mass_kg=best.params["damper_mass_kg"]) | {"name": "passive_optimum"}]
    rows += [_row(fr, ref, ref_ms) for fr in sweep]
    rows.append(_row(oracle, ref, ref_ms))
    rows += [_row(fr, ref, ref_ms) for fr in laws.values()]
    groups = list(dict.fromkeys(a for a, _ in agents))
    for algo in groups:
        frs = [fr for a, fr in agents if a == algo]
        if not frs:
            continue
        peaks = np.array([fr.band_peak for fr in frs])
        rows += [_row(fr, ref, ref_ms) for fr in frs]
        mean = float(peaks.mean())
        ms_pct = np.array([100.0 * (np.mean(fr.tip_amplitude[fr.in_band] ** 2) / ref_ms - 1.0) for fr in frs])
        rows.append({
            "name": algo,
            "band_peak_tip_amplitude_m": mean,
            "vs_passive_optimum_pct": 100.0 * (mean / ref - 1.0),
            "band_peak_std_m": float(peaks.std(ddof=1)) if len(peaks) > 1 else 0.0,
            "vs_passive_optimum_pct_std": float(100.0 * peaks.std(ddof=1) / ref) if len(peaks) > 1 else 0.0,
            "band_peak_min_m": float(peaks.min()),
            "band_peak_max_m": float(peaks.max()),
            "n_models": len(frs),
            "band_mean_square_vs_passive_optimum_pct": float(ms_pct.mean()),
            "band_mean_square_vs_passive_optimum_pct_std": float(ms_pct.std(ddof=1)) if len(frs) > 1 else 0.0,
            "band_peak_root_stress_pa": float(np.mean([fr.band_peak_stress for fr in frs])),
            "params": {"models": [fr.params["model"] for fr in frs]},
        })
    summary = {
        "env_id": "damper_env/SemiActiveDamper-v0",
        "settings": {"duration_s": settings.duration, "window_s": settings.window, "quick": settings.quick,
                     "frequencies_hz": freqs.tolist(), "in_band": in_band.tolist()},
        "controllers": rows,
        "wall_time_s": round(time.time() - t0, 1),
    }
    (out / "summary.json").write_text(json.dumps(summary, indent=1, default=float))
    keys = ["name", "band_peak_tip_amplitude_m", "vs_passive_optimum_pct", "band_peak_root_stress_pa",
            "peak_frequency_hz", "band_rms_tip_amplitude_m", "band_mean_square_vs_passive_optimum_pct",
            "actuator_work_per_cycle_at_peak_j", "friction_energy_per_cycle_at_peak_j",
            "band_peak_std_m", "n_models"]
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

        best_law = min(laws.values(), key=lambda r: r.band_peak) if laws else None
        best_agent = min((fr for _, fr in agents), key=lambda r: r.band_peak, default=None)
        agent_ctrl = None
        if best_agent is not None:
            model, _, cfg = load_model(Path(best_agent.params["model"]))
            agent_ctrl = (PolicyController(model, best_agent.name), cfg.get("env_kwargs") or {})
        plots.make_all(out, settings, best, sweep, oracle, laws, [fr for _, fr in agents], rows,
                       best_law, tuned, agent_ctrl)
    print(f"wrote {out}/summary.json, summary.csv, frequency_response.csv"
          + ("" if args.no_plots else " and PNG plots") + f" in {time.time() - t0:.0f} s")
    return summary


def markdown_table(rows) -> str:
    lines = ["| controller | band-peak tip amplitude (mm) | vs passive optimum | band mean square vs passive optimum "
             "| root stress (MPa) | peak at (Hz) | friction / actuator work per cycle at the peak (mJ) |",
             "|---|---|---|---|---|---|---|"]
    for r in rows:
        amp = f"{r['band_peak_tip_amplitude_m'] * 1e3:.3f}"
        pct = f"{r['vs_passive_optimum_pct']:+.1f} %"
        msp = r.get("band_mean_square_vs_passive_optimum_pct")
        ms = "-" if msp is None else f"{msp:+.1f} %"
        if r.get("n_models", 0) > 1:
            amp += f" ± {r['band_peak_std_m'] * 1e3:.3f}"
            pct += f" ± {r['vs_passive_optimum_pct_std']:.1f}"
            ms += f" ± {r['band_mean_square_vs_passive_optimum_pct_std']:.1f}"
        if "peak_frequency_hz" in r:
            work = (f"{r['friction_energy_per_cycle_at_peak_j'] * 1e3:.0f} / "
                    f"{r['actuator_work_per_cycle_at_peak_j'] * 1e3:+.0f}")
            lines.append(f"| {r['name']} | {amp} | {pct} | {ms} | {r['band_peak_root_stress_pa'] / 1e6:.1f} | "
                         f"{r['peak_frequency_hz']:.2f} | {work} |")
        else:
            lines.append(f"| {r['name']} | {amp} | {pct} | {ms} | {r['band_peak_root_stress_pa'] / 1e6:.1f} | - | - |")
    return "\n".join(lines)


if __name__ == "__main__":
    sys.exit(0 if main() else 1)
