"""The report of an evaluation: rows against the passive optimum, the IQM of seed groups, files.

``summary.json`` holds the settings, the physics (``env_kwargs``), one row per design
(``controllers``) and one per group of seeds (``groups``); every row names the env it ran
in (``env_id``: the agent's own env for agents, the 1 ms env for the baselines). The
top-level ``env_id`` is the env of the baselines.
"""

from __future__ import annotations

import csv
import dataclasses
import json
from pathlib import Path

import numpy as np

from damper_env import ENV_ID

from .protocol import EvalSettings, FrequencyResponse

__all__ = ["Evaluated", "iqm_summary", "design_row", "group_row", "table_rows", "group_summaries", "summary_dict",
           "write_summary", "markdown_table", "BASELINE_ENV_ID", "mode_label", "read_other_summary"]

#: the env every baseline runs in (passive sweep, oracles, classical laws)
BASELINE_ENV_ID = ENV_ID
#: the columns of summary.csv
CSV_KEYS = ["name", "band_peak_tip_amplitude_m", "vs_passive_optimum_pct", "vs_passive_optimum_pct_iqm",
            "band_peak_root_stress_pa", "peak_frequency_hz", "band_rms_tip_amplitude_m",
            "band_mean_square_vs_passive_optimum_pct", "actuator_work_per_cycle_at_peak_j",
            "friction_energy_per_cycle_at_peak_j", "actuator_power_at_peak_w", "dissipative", "band_peak_std_m",
            "n_models"]


@dataclasses.dataclass
class Evaluated:
    """Every evaluated design: the passive sweep and its optimum, the scheduled oracle, the
    classical laws (and per-frequency oracles) by name, and the agents as (group, response)."""

    best: FrequencyResponse
    sweep: list
    oracle: FrequencyResponse
    laws: dict
    agents: list

    def responses(self) -> list:
        """Every response once, in the report's order (the optimum is one of the sweep)."""
        return self.sweep + [self.oracle] + list(self.laws.values()) + [fr for _, fr in self.agents]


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


def _mean_square(fr) -> float:
    return float(np.mean(fr.tip_amplitude[fr.in_band] ** 2))


def design_row(fr, ref_peak, ref_ms=None, dissipative=False, env_id=BASELINE_ENV_ID, **extra) -> dict:
    """One design's row: its band peak against the passive optimum's ``ref_peak`` (and band
    mean square against ``ref_ms``), stress, energy per cycle and power at the peak."""
    ms = _mean_square(fr)
    return {
        "name": fr.name,
        "env_id": env_id,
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


def _std(x) -> float:
    return float(np.std(x, ddof=1)) if len(x) > 1 else 0.0


def group_row(name, frs, ref, ref_ms, stress_ref, dissipative=False) -> dict:
    """The row of a group of seeds: the mean band peak, the IQM of the per-seed change with its
    bootstrap CI, the worst seed, and the means of the energy columns. ``env_id``: that of its
    agents (a group holds one env: the env's suffix is part of the group's name)."""
    peaks = np.array([fr.band_peak for fr in frs])
    pct = 100.0 * (peaks / ref - 1.0)
    ms_pct = np.array([100.0 * (np.mean(fr.tip_amplitude[fr.in_band] ** 2) / ref_ms - 1.0) for fr in frs])
    stress_pct = np.array([100.0 * (fr.band_peak_stress / stress_ref - 1.0) for fr in frs])
    s = iqm_summary(pct)
    mean = float(peaks.mean())
    return {
        "name": name,
        "env_id": frs[0].params.get("env_id", BASELINE_ENV_ID),
        "band_peak_tip_amplitude_m": mean,
        "vs_passive_optimum_pct": 100.0 * (mean / ref - 1.0),
        "vs_passive_optimum_pct_iqm": s["iqm"],
        "vs_passive_optimum_pct_ci95": s["ci95"],
        "vs_passive_optimum_pct_per_seed": pct.tolist(),
        "vs_passive_optimum_pct_worst": s["worst"],
        "root_stress_vs_passive_optimum_pct_iqm": iqm_summary(stress_pct)["iqm"],
        "band_peak_std_m": _std(peaks),
        "vs_passive_optimum_pct_std": float(100.0 * peaks.std(ddof=1) / ref) if len(peaks) > 1 else 0.0,
        "band_peak_min_m": float(peaks.min()),
        "band_peak_max_m": float(peaks.max()),
        "n_models": len(frs),
        "band_mean_square_vs_passive_optimum_pct": float(ms_pct.mean()),
        "band_mean_square_vs_passive_optimum_pct_std": _std(ms_pct),
        "band_peak_root_stress_pa": float(np.mean([fr.band_peak_stress for fr in frs])),
        "actuator_work_per_cycle_at_peak_j": float(np.mean([fr.actuator_work_per_cycle[fr.peak_index] for fr in frs])),
        "actuator_power_at_peak_w": float(np.mean([_power_at_peak(fr) for fr in frs])),
        "dissipative": bool(dissipative),
        "params": {"models": [fr.params.get("model") for fr in frs], "seeds": [fr.params.get("seed") for fr in frs]},
    }


def table_rows(ev: Evaluated, physics: dict) -> list[dict]:
    """Every row of ``summary.json``'s ``controllers``: the passive optimum, the sweep, the
    oracle, the laws, then each agent group's seeds followed by the group's row.

    Dissipative: the design cannot do positive work on the blades (the passive dampers, and
    every actuated design when the physics is ``actuation="dissipative"`` or ``"brake"``)."""
    best = ev.best
    ref = best.band_peak
    ref_ms = _mean_square(best)
    diss = physics.get("actuation") in ("dissipative", "brake")
    rows = [design_row(best, ref, ref_ms, True, damper_mass_kg=best.params["damper_mass_kg"])
            | {"name": "passive_optimum"}]
    rows += [design_row(fr, ref, ref_ms, True) for fr in ev.sweep]
    rows.append(design_row(ev.oracle, ref, ref_ms, diss))
    rows += [design_row(fr, ref, ref_ms, diss) for fr in ev.laws.values()]
    for group in dict.fromkeys(a for a, _ in ev.agents):
        frs = [fr for a, fr in ev.agents if a == group]
        rows += [design_row(fr, ref, ref_ms, diss, env_id=fr.params["env_id"]) for fr in frs]
        rows.append(group_row(group, frs, ref, ref_ms, best.band_peak_stress, diss))
    return rows


def group_summaries(rows) -> list[dict]:
    """``summary.json``'s ``groups``: the IQM, CI, worst and per-seed values of each group row."""
    return [{"name": r["name"], "env_id": r["env_id"], "n_seeds": r["n_models"],
             "iqm_vs_passive_optimum_pct": r["vs_passive_optimum_pct_iqm"],
             "ci95_vs_passive_optimum_pct": r["vs_passive_optimum_pct_ci95"],
             "worst_vs_passive_optimum_pct": r["vs_passive_optimum_pct_worst"],
             "per_seed_vs_passive_optimum_pct": r["vs_passive_optimum_pct_per_seed"],
             "seeds": r["params"]["seeds"]}
            for r in rows if "n_models" in r]


def summary_dict(settings: EvalSettings, freqs, in_band, physics: dict, rows, wall_time_s: float) -> dict:
    """The content of ``summary.json``."""
    return {
        "env_id": BASELINE_ENV_ID,
        "settings": {"duration_s": settings.duration, "window_s": settings.window, "quick": settings.quick,
                     "frequencies_hz": freqs.tolist(), "in_band": in_band.tolist(),
                     "metric": "half peak-to-peak of the absolute tip displacement, larger blade"},
        "env_kwargs": physics,
        "controllers": rows,
        "groups": group_summaries(rows),
        "wall_time_s": wall_time_s,
    }


def write_summary(out: Path, summary: dict, responses) -> None:
    """``summary.json``, ``summary.csv`` and ``frequency_response.csv`` (every response of
    ``responses`` at every frequency) in the folder ``out``."""
    out = Path(out)
    (out / "summary.json").write_text(json.dumps(summary, indent=1, default=float))
    with open(out / "summary.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=CSV_KEYS, extrasaction="ignore")
        w.writeheader()
        for r in summary["controllers"]:
            w.writerow(r)
    with open(out / "frequency_response.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["name", "frequency_hz", "in_band", "tip_amplitude_m", "tip_left_m", "tip_right_m",
                    "root_stress_pa", "friction_energy_left_j_per_cycle", "friction_energy_right_j_per_cycle",
                    "mean_radial_load_n"])
        for fr in responses:
            for i, f in enumerate(fr.frequencies):
                w.writerow([fr.name, f, bool(fr.in_band[i]), fr.tip_amplitude[i], *fr.tip_amplitude_lr[i],
                            fr.root_stress[i], *fr.friction_energy_per_cycle[i], fr.mean_radial_load[i]])


def mode_label(physics: dict) -> str:
    """The label of an evaluation's physics in the Pareto plot."""
    return f"actuation={physics.get('actuation', 'semi-active')}"


def read_other_summary(path) -> tuple:
    """(label, rows) of another evaluation's summary.json, for the Pareto plot."""
    from .models import EvalError

    p = Path(path)
    try:
        data = json.loads(p.read_text())
        rows = data["controllers"]
        physics = data.get("env_kwargs") or {}
    except (OSError, ValueError, KeyError, TypeError) as err:
        raise EvalError(f"--pareto-with {path}: not a readable evaluate.py summary.json ({err})") from None
    return mode_label(physics), rows


def markdown_table(rows) -> str:
    """The rows as a markdown table (mm, %, MPa, Hz, mJ, W)."""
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
