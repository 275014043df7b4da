"""The report of the evaluation across contexts: per-context rows, the envelope's statistics,
``summary.json``, ``contexts.csv``, ``contexts_frequency_response.csv`` and ``contexts.png``.

Every ratio is of band peaks (time domain): ``vs_passive_optimum_pct`` against the
per-context passive optimum, ``vs_fixed_design_pct`` against the fixed design at that
context (negative is better). A group of seeds gets ``report.iqm_summary`` (IQM, 95 %
bootstrap CI, worst seed) per context, and over a split of the mean over its contexts.
"""

from __future__ import annotations

import csv
import functools
import json
from pathlib import Path

import numpy as np

from .baselines import combine_oracle
from .report import BASELINE_ENV_ID, iqm_summary

__all__ = ["collect_contexts", "context_entry", "earlier_default_iqm", "EARLIER_DEFAULT_SUMMARY", "context_rows", "envelope_summary", "context_summary", "write_context_summary",
           "context_plot", "context_table", "METHOD"]

#: how each baseline is obtained (summary.json's ``method``)
METHOD = {
    "passive_optimum": "HBM screen (damper_env.hbm.design.passive_sweep, no refinement) of the mass grid at each "
                       "context, then the HBM-best mass and its two grid neighbours run in time (1 ms env, "
                       "actuation='passive', contexts fixed); the best of these time-domain band peaks",
    "fixed_design": "the grid mass whose worst HBM ratio (band peak / the context's HBM optimum) over the contexts of "
                    "split interpolation or nominal is smallest (all contexts if there are none), then run in time "
                    "at every context; its time-domain band peaks are reported",
    "scheduled_oracle": "the best constant load per frequency (1 ms env, ConstantLoad) among the centrifugal loads of "
                        "the mass grid, capped at the actuator's range",
    "tuned_laws": "agents/tuned_laws.json (nominal tuning), 1 ms env, contexts fixed",
    "models": "each run's env_kwargs with contexts replaced by the context's single values, in the run's env",
}


def context_entry(entries, ctx: dict) -> dict:
    """The entry of ``summary["contexts"]`` whose context has the values of ``ctx`` (each
    within 1e-9 relative; names ``ctx`` does not give are not compared)."""
    for e in entries:
        if all(abs(e["context"][k] - v) <= 1e-9 * abs(v) for k, v in ctx.items()):
            return e
    raise KeyError(f"no context {ctx} in the summary")


#: the evaluation across the envelope of the default run before the identifying table (the
#: asymmetric critic on the bare action, ``docs/results/models_envelope``), relative to the
#: repository's root: the benchmarks' "earlier envelope default" column
EARLIER_DEFAULT_SUMMARY = "docs/results/envelope_asymmetric_run/summary.json"


def earlier_default_iqm(root: Path, ctx: dict) -> float:
    """The earlier envelope default's IQM band peak at ``ctx``, % against that context's passive
    optimum (``EARLIER_DEFAULT_SUMMARY`` under ``root``)."""
    entries = _summary_contexts(Path(root) / EARLIER_DEFAULT_SUMMARY)
    return float(context_entry(entries, ctx)["groups"]["sac"]["vs_passive_optimum_pct"]["iqm"])


@functools.cache
def _summary_contexts(path: Path) -> list:
    """A committed summary's ``contexts``, read once per process (the file is about 10 MB)."""
    return json.loads(path.read_text())["contexts"]


def collect_contexts(plan, results: dict) -> list[dict]:
    """Per context: {'passive': {mass index: fr}, 'optimum', 'fixed', 'oracle', 'laws', 'agents'}."""
    out = []
    for c in range(len(plan.points)):
        passive = {j: results[f"ctx{c}:passive:{j}"] for j in plan.verified[c]}
        loads = plan.loads[c]
        oracle = combine_oracle([results[f"ctx{c}:oracle:{i}"] for i in range(len(loads))], loads, plan.freqs,
                                plan.in_band)
        laws = {name: results[f"ctx{c}:law:{name}"] for name in plan.tuned}
        models = [results[label] for label, _ in plan.tasks if label.startswith(f"ctx{c}:model:")]
        out.append({"passive": passive, "optimum": min(passive.values(), key=lambda r: r.band_peak),
                    "fixed": passive[plan.fixed_index], "oracle": oracle, "laws": laws,
                    "agents": list(zip(plan.agent_groups, models))})
    return out


def _row(name, group, fr, opt, fixed, **extra) -> dict:
    return {"name": name, "group": group, "env_id": fr.params.get("env_id", BASELINE_ENV_ID),
            "band_peak_m": fr.band_peak,
            "vs_passive_optimum_pct": 100.0 * (fr.band_peak / opt - 1.0),
            "vs_fixed_design_pct": 100.0 * (fr.band_peak / fixed - 1.0),
            "band_peak_stress_pa": fr.band_peak_stress, "peak_frequency_hz": fr.peak_frequency, **extra}


def _group_stats(rows) -> dict:
    peaks = [r["band_peak_m"] for r in rows]
    return {"n_seeds": len(rows), "names": [r["name"] for r in rows],
            "band_peak_m": iqm_summary(peaks) | {"per_seed": peaks},
            "vs_passive_optimum_pct": iqm_summary([r["vs_passive_optimum_pct"] for r in rows])
            | {"per_seed": [r["vs_passive_optimum_pct"] for r in rows]},
            "vs_fixed_design_pct": iqm_summary([r["vs_fixed_design_pct"] for r in rows])
            | {"per_seed": [r["vs_fixed_design_pct"] for r in rows]}}


def context_rows(plan, c: int, d: dict) -> dict:
    """The entry of context ``c`` of summary.json's ``contexts``."""
    p = plan.points[c]
    opt, fixed = d["optimum"].band_peak, d["fixed"].band_peak
    masses = plan.masses
    j_opt = next(j for j, fr in d["passive"].items() if fr is d["optimum"])
    rows = [_row("passive_optimum", "passive_optimum", d["optimum"], opt, fixed, damper_mass_kg=masses[j_opt]),
            _row("fixed_design", "fixed_design", d["fixed"], opt, fixed, damper_mass_kg=plan.fixed_mass)]
    for j, fr in d["passive"].items():
        rows.append(_row(f"passive_{masses[j]:.4g}kg", "passive", fr, opt, fixed, damper_mass_kg=masses[j],
                         hbm_band_peak_m=float(plan.screen[c, j])))
    rows.append(_row("scheduled_oracle", "scheduled_oracle", d["oracle"], opt, fixed,
                     best_load_n=d["oracle"].params["best_load_N"]))
    for name, fr in d["laws"].items():
        rows.append(_row(name, "tuned_law", fr, opt, fixed, tuned_in_this_physics=bool(plan.tuned_here)))
    for group, fr in d["agents"]:
        rows.append(_row(fr.name, group, fr, opt, fixed, seed=fr.params.get("seed"), model=fr.params.get("model")))
    groups = {}
    for g in dict.fromkeys(g for g, _ in d["agents"]):
        groups[g] = _group_stats([r for r in rows if r["group"] == g])
    screen = plan.screen[c]
    return {"context": dict(p.full), "given": dict(p.given), "label": p.label, "split": p.split,
            "passive_optimum_kg": float(masses[j_opt]), "passive_optimum_band_peak_m": opt,
            "fixed_design_band_peak_m": fixed,
            "hbm_screen": {"masses_kg": list(masses), "band_peak_m": [None if np.isnan(v) else float(v)
                                                                       for v in screen],
                           "best_kg": float(masses[int(np.nanargmin(screen))]),
                           "verified_kg": [float(masses[j]) for j in plan.verified[c]]},
            "rows": rows, "groups": groups}


def _split_summary(entries) -> dict:
    """Over the contexts ``entries`` of one split: each row name present at all of them (mean
    and per-context values), and each group (per-seed means over the contexts, IQM over seeds)."""
    labels = [e["label"] for e in entries]
    names = [r["name"] for r in entries[0]["rows"]]
    rows = {}
    for name in names:
        per = [next((r for r in e["rows"] if r["name"] == name), None) for e in entries]
        if any(r is None for r in per):
            continue
        rows[name] = {"group": per[0]["group"],
                      "band_peak_m_per_context": [r["band_peak_m"] for r in per]}
        for key in ("vs_passive_optimum_pct", "vs_fixed_design_pct"):
            vals = [r[key] for r in per]
            rows[name][f"{key}_mean"] = float(np.mean(vals))
            rows[name][f"{key}_per_context"] = vals
    groups = {}
    for g in entries[0]["groups"]:
        if not all(g in e["groups"] for e in entries):
            continue
        out = {"n_seeds": entries[0]["groups"][g]["n_seeds"], "names": entries[0]["groups"][g]["names"]}
        for key in ("vs_passive_optimum_pct", "vs_fixed_design_pct"):
            per_seed = np.mean([e["groups"][g][key]["per_seed"] for e in entries], axis=0)
            out[key] = iqm_summary(per_seed) | {"per_seed": per_seed.tolist()}
            out[f"{key}_per_context"] = [{"context": e["label"]} | {k: e["groups"][g][key][k]
                                                                     for k in ("iqm", "ci95", "worst")}
                                         for e in entries]
        groups[g] = out
    return {"contexts": labels, "n_contexts": len(entries), "rows": rows, "groups": groups}


def envelope_summary(plan, entries) -> dict:
    """summary.json's ``envelope``: the fixed design and each split's statistics."""
    use = [i for i, p in enumerate(plan.points) if p.split in ("interpolation", "nominal")] or \
        list(range(len(plan.points)))
    out = {"fixed_design_kg": plan.fixed_mass,
           "fixed_design_contexts": [plan.points[i].label for i in use],
           "fixed_design_worst_ratio_hbm": float(np.max(plan.fixed_ratios[use, plan.fixed_index])),
           "fixed_design_ratio_time": [e["fixed_design_band_peak_m"] / e["passive_optimum_band_peak_m"]
                                       for e in entries]}
    for split in ("interpolation", "extrapolation", "nominal"):
        sel = [e for e in entries if e["split"] == split]
        out[split] = _split_summary(sel) if sel else None
    return out


def context_summary(plan, entries, physics: dict, wall_time_s: float, source: str) -> dict:
    """The content of summary.json."""
    s = plan.settings
    return {"env_id": BASELINE_ENV_ID, "mode": "contexts", "contexts_source": source,
            "settings": {"duration_s": s.duration, "window_s": s.window, "quick": s.quick,
                         "frequencies_hz": plan.freqs.tolist(), "in_band": plan.in_band.tolist(),
                         "mass_grid_kg": list(plan.masses),
                         "oracle_loads_n": [np.asarray(x).tolist() for x in plan.loads[:1]][0],
                         "metric": "band peak: the largest over the grid of the half peak-to-peak of the absolute "
                                   "tip displacement, larger blade, over the last window of each run"},
            "method": METHOD, "env_kwargs": physics, "contexts": entries,
            "envelope": envelope_summary(plan, entries), "wall_time_s": wall_time_s}


CSV_KEYS = ["context_index", "label", "split", "name", "group", "band_peak_m", "vs_passive_optimum_pct",
            "vs_fixed_design_pct", "band_peak_stress_pa", "peak_frequency_hz"]


def write_context_summary(out: Path, summary: dict, collected) -> None:
    out = Path(out)
    (out / "summary.json").write_text(json.dumps(summary, indent=1, default=float))
    with open(out / "contexts.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=CSV_KEYS, extrasaction="ignore")
        w.writeheader()
        for i, e in enumerate(summary["contexts"]):
            for r in e["rows"]:
                w.writerow({"context_index": i, "label": e["label"], "split": e["split"], **r})
    with open(out / "contexts_frequency_response.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["context_index", "name", "frequency_hz", "tip_amplitude_m", "root_stress_pa"])
        for i, d in enumerate(collected):
            frs = list(d["passive"].values()) + [d["oracle"], *d["laws"].values()] + [fr for _, fr in d["agents"]]
            for fr in frs:
                for k, f in enumerate(fr.frequencies):
                    w.writerow([i, fr.name, f, fr.tip_amplitude[k], fr.root_stress[k]])


def _best_law(entries) -> str | None:
    laws = [r["name"] for r in entries[0]["rows"] if r["group"] == "tuned_law"]
    if not laws:
        return None
    inside = [e for e in entries if e["split"] != "extrapolation"] or entries
    score = {n: np.mean([next(r for r in e["rows"] if r["name"] == n)["vs_passive_optimum_pct"] for e in inside])
             for n in laws}
    return min(score, key=score.get)


def context_plot(path: Path, summary: dict) -> None:
    """contexts.png: the band peak (mm, top) and its change against the per-context passive
    optimum (%, bottom) at each context, one line per design; groups as IQM with their CI."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import matplotlib.ticker

    entries = summary["contexts"]
    x = np.arange(len(entries))
    fig, (ax, ax2) = plt.subplots(2, 1, figsize=(max(7.0, 0.75 * len(entries) + 3), 7.5), sharex=True,
                                  gridspec_kw={"height_ratios": [3, 2]})
    opt = np.array([e["passive_optimum_band_peak_m"] for e in entries])

    def line(name, label, **kw):
        y = np.array([next((r["band_peak_m"] for r in e["rows"] if r["name"] == name), np.nan) for e in entries])
        ax.plot(x, y * 1e3, marker="o", label=label, **kw)
        ax2.plot(x, 100.0 * (y / opt - 1.0), marker="o", **kw)

    line("passive_optimum", "passive optimum per context (oracle)", color="k")
    line("fixed_design", f"fixed passive design {summary['envelope']['fixed_design_kg']:.3g} kg", color="0.5",
         ls="--")
    line("scheduled_oracle", "scheduled oracle (best constant load per frequency)", color="tab:green")
    law = _best_law(entries)
    if law:
        line(law, f"best tuned law: {law}", color="tab:orange")
    palette = ["tab:blue", "tab:red", "tab:purple", "tab:brown", "tab:pink", "tab:cyan", "tab:olive"]
    for gi, g in enumerate(entries[0]["groups"]):
        color = palette[gi % len(palette)]
        for axis, key, scale in ((ax, "band_peak_m", 1e3), (ax2, "vs_passive_optimum_pct", 1.0)):
            st = [e["groups"].get(g, {}).get(key) for e in entries]
            y = np.array([s["iqm"] if s else np.nan for s in st]) * scale
            lo = np.array([s["ci95"][0] if s else np.nan for s in st]) * scale
            hi = np.array([s["ci95"][1] if s else np.nan for s in st]) * scale
            label = f"{g} (IQM, 95 % CI, n={entries[0]['groups'][g]['n_seeds']})" if axis is ax else None
            axis.plot(x, y, marker="s", color=color, label=label)
            axis.fill_between(x, lo, hi, color=color, alpha=0.2)
    ax.set_ylabel("band-peak tip amplitude (mm)")
    ax.set_yscale("log")
    ax.yaxis.set_major_formatter(matplotlib.ticker.ScalarFormatter())
    ax.yaxis.set_minor_formatter(matplotlib.ticker.FormatStrFormatter("%.1f"))
    ax.tick_params(axis="y", which="minor", labelsize=7)
    ax.legend(fontsize=7)
    ax.set_title("band peak across contexts")
    ax2.axhline(0.0, color="k", lw=0.8)
    ax2.set_ylabel("vs passive optimum (%)")
    ax2.set_xticks(x, [f"{e['label']}\n{e['split']}" for e in entries], rotation=60, ha="right", fontsize=7)
    for a in (ax, ax2):
        a.grid(alpha=0.3, which="both")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def context_table(summary: dict) -> str:
    """A markdown table: each context's passive optimum, and each design's change against it."""
    entries = summary["contexts"]
    groups = list(entries[0]["groups"])
    names = [r["name"] for r in entries[0]["rows"] if r["group"] != "passive" and r["group"] not in groups]
    head = "| context | split | optimum (kg, mm) | " + " | ".join(names + [f"{g} (IQM)" for g in groups]) + " |"
    lines = [head, "|" + "---|" * (3 + len(names) + len(groups))]
    for e in entries:
        cells = []
        for n in names:
            r = next((r for r in e["rows"] if r["name"] == n), None)
            cells.append("-" if r is None else f"{r['vs_passive_optimum_pct']:+.1f} %")
        for g in groups:
            st = e["groups"].get(g)
            cells.append("-" if st is None else f"{st['vs_passive_optimum_pct']['iqm']:+.1f} %")
        lines.append(f"| {e['label']} | {e['split']} | {e['passive_optimum_kg']:.3g}, "
                     f"{e['passive_optimum_band_peak_m'] * 1e3:.3f} | " + " | ".join(cells) + " |")
    return "\n".join(lines)
