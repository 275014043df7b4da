"""The README's result tables, written from the committed result files.

    python -m agents.readme_tables --check    # exit 1 with a diff when a README table differs
    python -m agents.readme_tables --write    # rewrite the marked tables in README.md

Each generated table sits in README.md between ``<!-- table: NAME -->`` and
``<!-- /table -->``; ``TABLES`` maps NAME to the function that builds its markdown from
the files in ``SOURCES[NAME]`` (paths relative to the repository root). Numbers are
rounded here, once, from the stored values; a re-run that changes a result file changes
the table, and ``--check`` (run by ``tests/docs``) fails until the README follows.
"""

from __future__ import annotations

import argparse
import difflib
import json
import re
import sys
from functools import cache
from pathlib import Path
from statistics import median

import numpy as np

from agents.evaluation.context_report import EARLIER_DEFAULT_SUMMARY, context_entry

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
MINUS = "\u2212"

MARK = re.compile(r"(<!-- table: (?P<name>[\w-]+) -->\n)(?P<body>.*?)(<!-- /table -->)", re.S)


# ------------------------------------------------------------------------ formatting
def num(x: float, digits: int = 1, sign: bool = False) -> str:
    """``x`` with ``digits`` decimals, a typographic minus, ``+`` when ``sign``; never "-0"."""
    s = f"{x:+.{digits}f}" if sign else f"{x:.{digits}f}"
    if float(s) == 0.0:
        s = s.replace("-", "+" if sign else "")
    return s.replace("-", MINUS)


def pct(x: float, digits: int = 1) -> str:
    return f"{num(x, digits, sign=True)} %"


def bold(s: str, on: bool = True) -> str:
    return f"**{s}**" if on else s


def thousands(x: float) -> str:
    return f"{x:,.0f}"


def sig3(x: float) -> str:
    """Three significant figures with thousands separators (10259 -> 10,300)."""
    from math import floor, log10

    d = floor(log10(abs(x))) - 2
    return thousands(round(x, -d))


def rtol_str(x: float) -> str:
    m, e = f"{x:.0e}".split("e")
    return f"{m}e{int(e)}"


def _line(cells: list[str]) -> str:
    return "|" + "|".join(f" {c} " if c else " " for c in cells) + "|"


def table(header: list[str], rows: list[list[str]]) -> str:
    lines = [_line(header), "|" + "---|" * len(header)] + [_line(r) for r in rows]
    return "\n".join(lines) + "\n"


# ------------------------------------------------------------------------- sources
@cache
def load(rel: str) -> dict:
    return json.loads((ROOT / rel).read_text())


SUMMARY = "docs/results/summary.json"
DISSIPATIVE = "docs/results/dissipative/summary.json"
BRAKE = "docs/results/brake/summary.json"
BRAKE_CONVERGENCE = "benchmarks/results_brake_convergence.json"
VARIANTS = "benchmarks/results_variants.json"
OTHER_GRID = "benchmarks/results_other_grid.json"
CONVERGENCE = "benchmarks/results_dissipative_convergence.json"
PHYSICS = "benchmarks/results_physics.json"
ENV = "benchmarks/results_env.json"
HBM = "benchmarks/results_hbm.json"
SCREENED = "docs/results/screened/summary.json"
LOOKUP = "benchmarks/results_lookup_table.json"
LOOKUP_CONTEXTS = "benchmarks/results_lookup_contexts.json"
GAIN_ORACLE = "benchmarks/results_gain_oracle.json"
CONTEXT_ORACLE = "benchmarks/results_context_oracle.json"
IDENTIFY = "benchmarks/results_identify_contexts.json"
IDENTIFY_MU_K = "benchmarks/results_identify_contexts_mu_k.json"
IDENTIFY_DENSE = "benchmarks/results_identify_contexts_dense.json"
IDENTIFY_LOW_MU = "benchmarks/results_identify_contexts_low_mu.json"
#: the choice rule of the denser library on validation contexts (benchmarks/library_choice.py)
LIBRARY_CHOICE = "benchmarks/results_library_choice.json"
#: the same for the low-mu library (its rule is the denser library's)
LIBRARY_CHOICE_LOW_MU = "benchmarks/results_library_choice_low_mu.json"
LIBRARY_RULE = "benchmarks/results_library_rule.json"
BOUNDED = "benchmarks/results_bounded_residual.json"
DEFAULT_RUN = "benchmarks/results_default_run.json"
#: the default's models at 16 more held-out contexts (Sobol seed 17, drawn after every choice)
DEFAULT_RUN_17 = "benchmarks/results_default_run_seed17.json"
#: and at 16 contexts drawn after this session's choices (Sobol seed 19)
DEFAULT_RUN_19 = "benchmarks/results_default_run_seed19.json"
#: the default of session 37 (identify_lookup_mu_k), its models model by model, and at seed 17's contexts
MU_K_RUN = "benchmarks/results_identify_mu_k_run.json"
MU_K_RUN_17 = "benchmarks/results_identify_mu_k_run_seed17.json"
MU_K_RUN_19 = "benchmarks/results_identify_mu_k_run_seed19.json"
#: the default of session 38 (identify_lookup_dense), its models model by model, at seeds 7, 17 and 19
DENSE_RUN = "benchmarks/results_identify_dense_run.json"
DENSE_RUN_17 = "benchmarks/results_identify_dense_run_seed17.json"
DENSE_RUN_19 = "benchmarks/results_identify_dense_run_seed19.json"
RESIDUAL_GAIN = "benchmarks/results_residual_gain.json"
#: issue 20's attempt: the default stopped at 15k decisions (its first half), model by model, on
#: the grid and at the three held-out sets
HALF_RUN = ("benchmarks/results_default_15k_run.json", "benchmarks/results_default_15k_run_seed17.json",
            "benchmarks/results_default_15k_run_seed19.json")
#: the same attempt on today's default (the low-mu library), against its 30k run
HALF_RUN_LOW_MU = ("benchmarks/results_default_15k_low_mu_run.json",
                   "benchmarks/results_default_15k_low_mu_run_seed17.json",
                   "benchmarks/results_default_15k_low_mu_run_seed19.json")
#: the default of session 36 (identify_lookup, the residual not scaled), its models model by model
IDENTIFY_RUN = "benchmarks/results_identify_run.json"
SCREEN = "benchmarks/results_evaluate_screen.json"
ENVELOPE = "docs/results/envelope/summary.json"
ENVELOPE_NOMINAL_RUN = "docs/results/envelope_nominal_run/summary.json"
ENVELOPE_IDENTIFY_RUN = "docs/results/envelope_identify_run/summary.json"
ENVELOPE_MU_K_RUN = "docs/results/envelope_identify_mu_k_run/summary.json"
ENVELOPE_DENSE_RUN = "docs/results/envelope_identify_dense_run/summary.json"
#: the column of the session-38 default (identify_lookup_dense)
DENSE_RUN_LABEL = "SAC, session-38 default (identify_lookup_dense)"
#: the column of the session-37 default (identify_lookup_mu_k)
MU_K_RUN_LABEL = "SAC, session-37 default (identify_lookup_mu_k)"
#: the column of the session-36 default (identify_lookup, the residual not scaled by the gain)
IDENTIFY_RUN_LABEL = "SAC, session-36 default (identify_lookup, residual not scaled)"
ENVELOPE_EARLIER = EARLIER_DEFAULT_SUMMARY
#: the default run's rows
DEFAULT_LABEL = "SAC default (bounded residual on the identifying table)"
#: the column of the envelope default before the identifying table (issue 18's first 10 seeds)
EARLIER_LABEL = "SAC, earlier envelope default (asymmetric critic, no table), IQM"
THROUGHPUT = "benchmarks/results_contexts_throughput.json"
CYCLE = "benchmarks/results_cycle.json"
SPLIT = "benchmarks/results_training_split.json"
PILOTS = "benchmarks/results_envelope_pilots.json"
PILOTS23 = "benchmarks/results_learning_pilots.json"
MISMATCH = "benchmarks/results_objective_mismatch.json"
NOISE = "benchmarks/results_exploration_noise.json"


def rows_by_name(rel: str) -> dict:
    return {c["name"]: c for c in load(rel)["controllers"]}


def mm(m: float, digits: int = 3) -> str:
    return num(m * 1e3, digits)


def mj(j: float, sign: bool = False) -> str:
    return num(j * 1e3, 0, sign=sign)


# --------------------------------------------------------------------------- tables
#: (summary name, label, bold label, bold change) of the force actuator's baseline rows
BASELINES = [
    ("passive_optimum", "passive optimum ({mass:.2f} kg)", True, False),
    ("scheduled_oracle", "scheduled passive oracle (best constant load per frequency)", False, False),
    ("lyapunov_switching", "Lyapunov switching (Dupont et al. 1997)", False, False),
    ("homogeneous_friction", "modulated homogeneous friction (Inaudi 1997)", False, False),
    ("stick_release", "stick–release", False, False),
    ("twice_per_cycle", "twice-per-cycle modulation", False, False),
    ("synchronous_modulation", "synchronous modulation (Gaul & Nitsche 2000)", False, True),
    ("scheduled_synchronous", "scheduled synchronous (oracle: the law's best candidate per frequency)", False, False),
]

#: the classical laws (not oracles, not passive), named as in the prose
LAWS = {
    "lyapunov_switching": "Lyapunov switching",
    "homogeneous_friction": "homogeneous friction",
    "synchronous_modulation": "synchronous",
    "twice_per_cycle": "twice-per-cycle",
    "stick_release": "stick–release",
}


def baselines() -> str:
    c = rows_by_name(SUMMARY)
    rows = []
    for name, label, bold_label, bold_change in BASELINES:
        r = c[name]
        label = label.format(mass=c["passive_optimum"].get("damper_mass_kg", 0.0))
        rows.append([
            bold(label, bold_label),
            mm(r["band_peak_tip_amplitude_m"]),
            bold(pct(r["vs_passive_optimum_pct"]), bold_change),
            num(r["band_peak_root_stress_pa"] / 1e6, 1),
            f"{r['peak_frequency_hz']:.2f}",
            f"{mj(r['friction_energy_per_cycle_at_peak_j'])} / {mj(r['actuator_work_per_cycle_at_peak_j'], sign=True)}",
        ])
    return table(["controller", "band-peak tip amplitude (mm)", "vs passive optimum", "root stress at the peak (MPa)",
                  "peak at (Hz)", "friction / actuator work per cycle at the peak (mJ)"], rows)


def _group_cells(iqm, ci, worst, per_seed, n, strong=False):
    return [str(n), bold(f"{pct(iqm)} [{num(ci[0], 1, True)}, {num(ci[1], 1, True)}]", strong), pct(worst),
            ", ".join(num(p, 1, True) for p in per_seed)]


def agents() -> str:
    c = rows_by_name(SUMMARY)
    tip = load(VARIANTS)["variants"]["tip_only"]["summary"]["model.zip"]
    rows = []
    spec = [
        ("sac", "SAC, per-cycle env: the nominal-only run (the default before issue 18; 40k decisions, reward on "
                "tips and root stress)", True),
        ("tip_only", "SAC, per-cycle env, tip-only reward (`stress_weight=0`), 40k", False),
        ("untrained_sac", "its untrained networks (`untrained_sac`)", False),
        ("sac_1ms", "SAC, 1 ms env (400k steps)", False),
        ("sac_1ms_best", "SAC, 1 ms env, best checkpoints", False),
        ("untrained_sac_1ms", "its untrained networks (`untrained_sac_1ms`)", False),
    ]
    for name, label, strong in spec:
        if name == "tip_only":
            cells = _group_cells(tip["iqm"], tip["ci95"], tip["worst"], tip["per_seed_pct"], tip["n"])
            stress = tip["root_stress"]["iqm"]
        else:
            r = c[name]
            cells = _group_cells(r["vs_passive_optimum_pct_iqm"], r["vs_passive_optimum_pct_ci95"],
                                 r["vs_passive_optimum_pct_worst"], r["vs_passive_optimum_pct_per_seed"],
                                 r["n_models"], strong)
            stress = r["root_stress_vs_passive_optimum_pct_iqm"]
        rows.append([bold(label, strong), *cells, bold(pct(stress), strong)])
    return table(["agents (final models unless marked)", "seeds", "band peak vs passive optimum: IQM [95 % CI]",
                  "worst seed", "per seed (%)", "root stress vs passive optimum, IQM"], rows)


def other_grid() -> str:
    g = load(OTHER_GRID)
    rows = [[str(s), pct(a), pct(b), num(b - a, 1, True)]
            for s, a, b in zip(g["seeds"], g["evaluation_grid_pct"], g["other_grid_pct"])]
    rows.append(["IQM", pct(g["evaluation_grid_iqm_pct"]), pct(g["other_grid_iqm_pct"]),
                 num(g["other_grid_iqm_pct"] - g["evaluation_grid_iqm_pct"], 1, True)])
    rows.append(["worst seed", pct(max(g["evaluation_grid_pct"])), pct(g["other_grid_worst_pct"]), ""])
    return table(["seed", "evaluation grid (48 frequencies)", f"other grid ({len(g['frequencies_hz'])} frequencies)",
                  "difference (points)"], rows)


def _passive_row(c: dict, label: str = "") -> list[str]:
    """The passive optimum's row of a mode's table: mass, band peak, work and power."""
    p = c["passive_optimum"]
    return [f"passive optimum ({p['damper_mass_kg']:.2f} kg){label}",
            f"{mm(p['band_peak_tip_amplitude_m'])} mm, {pct(p['vs_passive_optimum_pct'])}",
            mj(p["actuator_work_per_cycle_at_peak_j"]), num(p["actuator_power_at_peak_w"], 0)]


def dissipative() -> str:
    c = rows_by_name(DISSIPATIVE)
    rows = [_passive_row(c)]
    best_law = min(LAWS, key=lambda n: c[n]["vs_passive_optimum_pct"])
    labels = [("scheduled_oracle", "scheduled constant-command oracle"),
              ("lyapunov_switching", "Lyapunov switching"), ("homogeneous_friction", "modulated homogeneous friction"),
              ("synchronous_modulation", "synchronous modulation"), ("twice_per_cycle", "twice-per-cycle modulation"),
              ("stick_release", "stick–release")]
    for name, label in labels:
        r = c[name]
        rows.append([label, bold(pct(r["vs_passive_optimum_pct"]), name == best_law),
                     mj(r["actuator_work_per_cycle_at_peak_j"]), num(r["actuator_power_at_peak_w"], 1)])
    s, u = c["sac"], c["untrained_sac"]
    lo, hi = s["vs_passive_optimum_pct_ci95"]
    rows.append([f"SAC, per-cycle env, 40k decisions, tip-only reward, {s['n_models']} seeds",
                 f"IQM {pct(s['vs_passive_optimum_pct_iqm'])} [{num(lo, 1, True)}, {num(hi, 1, True)}], per seed "
                 + ", ".join(num(x, 1, True) for x in s["vs_passive_optimum_pct_per_seed"]),
                 f"{mj(s['actuator_work_per_cycle_at_peak_j'])} (mean)", num(s["actuator_power_at_peak_w"], 1)])
    lo, hi = u["vs_passive_optimum_pct_ci95"]
    rows.append(["its untrained networks", f"IQM {pct(u['vs_passive_optimum_pct_iqm'])} [{num(lo, 1, True)}, "
                 f"{num(hi, 1, True)}]", mj(u["actuator_work_per_cycle_at_peak_j"]),
                 num(u["actuator_power_at_peak_w"], 1)])
    return table(["controller (tuned or trained in this mode)", "band peak vs passive optimum",
                  "actuator work per cycle at the peak (mJ)", "actuator mean power at the peak (W)"], rows)


#: the brake's laws (``agents/tuned_laws_brake.json``): the force actuator's, with their loads
#: as clamp forces, and two of its own
BRAKE_LAWS = {
    "constant_load": "constant clamp",
    "clipped_optimal_brake": "clipped-optimal on–off clamp (measures v_r)",
    "lyapunov_switching": "Lyapunov switching (on–off clamp)",
    "homogeneous_friction": "homogeneous friction",
    "synchronous_modulation": "synchronous clamp",
    "twice_per_cycle": "twice-per-cycle clamp",
    "stick_release": "stick–release",
}


def _iqm_cell(r) -> str:
    lo, hi = r["vs_passive_optimum_pct_ci95"]
    return (f"IQM {pct(r['vs_passive_optimum_pct_iqm'])} [{num(lo, 1, True)}, {num(hi, 1, True)}], worst seed "
            f"{pct(max(r['vs_passive_optimum_pct_per_seed']))}")


def brake() -> str:
    c = rows_by_name(BRAKE)
    rows = [_passive_row(c, ", the released brake")]
    best_law = min(BRAKE_LAWS, key=lambda n: c[n]["vs_passive_optimum_pct"])
    for name, label in [("scheduled_oracle", "scheduled constant-clamp oracle (best per frequency)"),
                        *BRAKE_LAWS.items()]:
        r = c[name]
        rows.append([label, bold(pct(r["vs_passive_optimum_pct"]), name == best_law),
                     mj(r["actuator_work_per_cycle_at_peak_j"]), num(r["actuator_power_at_peak_w"], 1)])
    s, u = c["sac"], c["untrained_sac"]
    rows.append([f"SAC, per-cycle env, 40k decisions, {s['n_models']} seeds", _iqm_cell(s),
                 f"{mj(s['actuator_work_per_cycle_at_peak_j'])} (mean)", num(s["actuator_power_at_peak_w"], 1)])
    rows.append(["its untrained networks", _iqm_cell(u), mj(u["actuator_work_per_cycle_at_peak_j"]),
                 num(u["actuator_power_at_peak_w"], 1)])
    return table(["controller (tuned or trained with the brake)", "band peak vs passive optimum",
                  "brake work per cycle at the peak (mJ)", "brake mean power at the peak (W)"], rows)


def brake_per_seed() -> str:
    c = rows_by_name(BRAKE)
    s, u = c["sac"], c["untrained_sac"]
    return table(["seed"] + [str(i) for i in range(len(s["vs_passive_optimum_pct_per_seed"]))],
                 [["SAC, trained"] + [num(x, 1, True) for x in s["vs_passive_optimum_pct_per_seed"]],
                  ["untrained"] + [num(x, 1, True) for x in u["vs_passive_optimum_pct_per_seed"]]])


def brake_convergence() -> str:
    g = load(BRAKE_CONVERGENCE)["convergence"]
    labels = {"constant": "constant clamp 0.3 F_b,max", "onoff_2x": "on–off clamp at 2× the frequency",
              "random": "random clamps, new every 1 ms"}
    steps = [r["substep_ms"] for r in g["constant"]]
    head = ["command: tip amplitude (mm) / brake dissipation per cycle (mJ)"] + [
        bold(f"{h:g} ms (used)", True) if h == 0.5 else f"{h:g} ms" for h in steps]
    rows = [[labels[k]] + [f"{num(r['tip_amplitude_mm'], 4)} / {num(r['brake_mj_per_cycle'], 2)}" for r in g[k]]
            for k in labels]
    return table(head, rows)


def modes() -> str:
    f, d = rows_by_name(SUMMARY), rows_by_name(DISSIPATIVE)

    def law_cell(c, strong):
        n = min(LAWS, key=lambda k: c[k]["vs_passive_optimum_pct"])
        r = c[n]
        return (f"{LAWS[n]}, {bold(pct(r['vs_passive_optimum_pct']), strong)}, "
                f"{mj(r['actuator_work_per_cycle_at_peak_j'], True)} mJ{' per cycle' if strong else ''} "
                f"({num(r['actuator_power_at_peak_w'], 1, True)} W)")

    def sac_cell(r, what):
        return (f"{pct(r['vs_passive_optimum_pct_iqm'])} ({r['n_models']} seeds, {what}), "
                f"{mj(r['actuator_work_per_cycle_at_peak_j'], True)} mJ ({num(r['actuator_power_at_peak_w'], 1, True)} W)")

    rows = [["best tuned law", law_cell(f, True), law_cell(d, False)],
            ["SAC, per-cycle env, 40k (IQM)", sac_cell(f["sac"], "the default reward"),
             sac_cell(d["sac"], "tip-only reward")]]
    b = rows_by_name(BRAKE)
    n = min(BRAKE_LAWS, key=lambda k: b[k]["vs_passive_optimum_pct"])
    rows[0].append(f"{BRAKE_LAWS[n]}, {pct(b[n]['vs_passive_optimum_pct'])}, "
                   f"{mj(b[n]['actuator_work_per_cycle_at_peak_j'], True)} mJ ({num(b[n]['actuator_power_at_peak_w'], 1, True)} W)")
    rows[1].append(sac_cell(b["sac"], "the default reward"))
    return table(["", 'force actuator (`"semi-active"`)', 'strictly dissipative (`"dissipative"`, cannot stick)',
                  'the brake (`"brake"`, sticks)'], rows)


def convergence() -> str:
    g = load(CONVERGENCE)
    rows = {a: sorted((r for r in g["rows"] if r["actuation"] == a), key=lambda r: -r["substep_ms"])
            for a in ("dissipative", "semi-active")}
    used = g["env_dissipative_substep_ms"]
    head = ["substep (ms)"] + [bold(f"{r['substep_ms']:g} (used)", True) if r["substep_ms"] == used
                               else f"{r['substep_ms']:g}" for r in rows["dissipative"]]
    body = [
        ["tip amplitude, dissipative (mm)"] + [num(r["tip_amplitude_mm"], 3) for r in rows["dissipative"]],
        ["friction per cycle, dissipative (mJ)"] + [num(r["friction_mj_per_cycle"], 0) for r in rows["dissipative"]],
        ["tip amplitude, force actuator (mm)"] + [num(r["tip_amplitude_mm"], 3) for r in rows["semi-active"]],
    ]
    return table(head, body)


def passive_sweep() -> str:
    c = load(SUMMARY)["controllers"]
    best = rows_by_name(SUMMARY)["passive_optimum"]["damper_mass_kg"]
    sweep = sorted((r for r in c if r["name"].startswith("passive_0")), key=lambda r: r["params"]["damper_mass_kg"])
    head = ["mass (kg)"] + [f"{r['params']['damper_mass_kg']:.2f}" for r in sweep]
    body = [["band peak (mm)"] + [bold(mm(r["band_peak_tip_amplitude_m"]), r["params"]["damper_mass_kg"] == best)
                                  for r in sweep]]
    return table(head, body)


def physics() -> str:
    p = load(PHYSICS)
    ours = p["ours_wall_per_sim_s"]
    b = p["solve_ivp_best"]
    rk = p["rk4_wall_per_sim_s_scaled"]
    rows = [
        ["ours: exact piecewise-linear exponential, 0.5 ms substeps", f"{num(ours * 1e3, 1)} ms",
         f"**{p['ours_sim_s_per_wall_s']:.0f}** (goal ≥ 100)", "1"],
        [f"`solve_ivp` {b['method']}, rtol {rtol_str(b['rtol'])}: the cheapest run that reaches 1 % "
         f"({num(b['amp_err'] * 100, 2)} % off ours)", f"{b['wall']:.0f} s", f"{1 / b['wall']:.2g}",
         f"{sig3(b['wall'] / ours)}× slower"],
        [f"fixed-step RK4 (the seed's integrator) at its stability limit, h = {p['rk4_step_s'] * 1e6:.2f} µs",
         f"{rk:.0f} s", f"{1 / rk:.2g}", f"{sig3(rk / ours)}× slower"],
    ]
    return table(["integrator, 1 s of response at 23.5 Hz", "wall time per simulated second", "simulated s per wall s",
                  "ratio"], rows)


def env() -> str:
    e = load(ENV)
    s = {r["actions"]: r for r in e["single_env"]}
    v = {(r["actions"], r["num_envs"]): r for r in e["vector_env"]}
    rows = [[f"single env through `gymnasium.make`, µs/step (Pendulum-v1: {s['smooth']['pendulum_us_per_step']:.1f} / "
             f"{s['random']['pendulum_us_per_step']:.1f})",
             f"{s['smooth']['damper_us_per_step']:.1f} (**{s['smooth']['ratio_damper_over_pendulum']:.1f}×** Pendulum)",
             f"{s['random']['damper_us_per_step']:.1f} (**{s['random']['ratio_damper_over_pendulum']:.1f}×**)"],
            ["its physics alone (the compiled call it binds), µs/step, and its share of the step",
             f"{s['smooth']['physics_us_per_step']:.1f} ({100 * s['smooth']['physics_share']:.0f} %)",
             f"{s['random']['physics_us_per_step']:.1f} ({100 * s['random']['physics_share']:.0f} %)"]]
    for n in sorted({k[1] for k in v}):
        sm, rd = v[("smooth", n)], v[("random", n)]
        rows.append([f"native vector env vs `SyncVectorEnv`, {n} envs",
                     f"{thousands(sm['native_env_steps_per_s'])} vs {thousands(sm['sync_env_steps_per_s'])} steps/s "
                     f"(**{sm['ratio_native_over_sync']:.1f}×**)",
                     f"{thousands(rd['native_env_steps_per_s'])} vs {thousands(rd['sync_env_steps_per_s'])} "
                     f"(**{rd['ratio_native_over_sync']:.1f}×**)"])
    return table(["", "smooth actions", "random actions"], rows)


def hbm() -> str:
    h = load(HBM)
    cases = [(f"passive {float(m):.2f} kg", r) for m, r in sorted(h["passive"].items(), key=lambda kv: float(kv[0]))]
    cases.append(("tuned synchronous law (schedule, 1 ms hold)", h["tuned_synchronous_law"]))
    rows = [[name, mm(r["band_peak_time_mm"] * 1e-3), mm(r["band_peak_hbm_mm"] * 1e-3),
             pct(r["band_peak_error_pct"], 2), f"{num(r['max_abs_error_in_band_pct'], 2)} % ({r['at_hz']:.1f} Hz)",
             f"{num(r['max_abs_error_out_of_band_pct'], 2)} %"] for name, r in cases]
    return table(["design", "band peak, time marching (mm)", "band peak, HBM (mm)", "HBM error at the peak",
                  "largest in-band error", "largest out-of-band error"], rows)


def oracle_gap() -> str:
    c = rows_by_name(SCREENED)
    spec = [("passive_optimum", "passive optimum ({mass:.2f} kg)"),
            ("synchronous_modulation", "synchronous modulation, tuned"),
            ("scheduled_synchronous", "scheduled synchronous (oracle: the law's best candidate per frequency)"),
            ("optimal_periodic_schedule", "**optimal periodic schedule** (oracle: mean, 1×, 2× per frequency by HBM, "
                                          "marched in time)"),
            ("optimal_schedule_table", "lookup table (the same search at 30 other frequencies; the nearest entry "
                                       "to the observed frequency)"),
            ("sac", "SAC, per-cycle env, the nominal-only run: IQM of 10 seeds"),
            ("untrained_sac", "its untrained networks: IQM")]
    opt = c["optimal_periodic_schedule"]["vs_passive_optimum_pct"]
    rows = []
    for name, label in spec:
        r = c.get(name)
        if r is None:  # a row the committed evaluation does not have
            continue
        change = r.get("vs_passive_optimum_pct_iqm", r["vs_passive_optimum_pct"])
        rows.append([label.format(mass=c["passive_optimum"].get("damper_mass_kg", 0.0)),
                     mm(r["band_peak_tip_amplitude_m"]), pct(change), num(r["band_peak_root_stress_pa"] / 1e6, 1),
                     num(r["actuator_power_at_peak_w"], 1), "–" if name == "passive_optimum" else
                     num(change - opt, 1, True)])
    return table(["design", "band-peak tip (mm; seed mean for groups)", "vs passive optimum",
                  "root stress at the peak (MPa)", "actuator power at the peak (W)",
                  "points above the optimal schedule"], rows)


def lookup_table() -> str:
    d = load(LOOKUP)
    labels = {"evaluation": "evaluation grid (48 frequencies, seed 12345)",
              "second": "second grid (47 frequencies, 22.02–28.92 Hz, seed 777)"}
    rows = []
    for key, g in d["grids"].items():
        for interp in ("nearest", "linear"):
            r = g[interp]
            above = r.get("points_above_the_oracle")
            rows.append([labels[key], bold(interp, interp == "nearest"), mm(r["band_peak_m"]),
                         f"{r['peak_frequency_hz']:.2f}", pct(r["vs_passive_reference_pct"]),
                         num(r["band_peak_root_stress_pa"] / 1e6, 1), "–" if above is None else num(above, 1, True)])
    return table(["grid", "table lookup", "band-peak tip (mm)", "at (Hz)", "vs passive optimum of the grid",
                  "root stress at the peak (MPa)", "points above the optimal schedule"], rows)


def lookup_contexts() -> str:
    d = load(LOOKUP_CONTEXTS)
    gains = load(GAIN_ORACLE)["contexts"]
    entries = [{**e, "gain_oracle": context_entry(gains, e["context"])} for e in d["contexts"]]
    cols = ("nominal_table", "scaled_table", "feasible_scaled_table", "limit_scaled_table", "adaptive_table")
    rows = []
    for e in entries:
        c, g = e["context"], e["gain_oracle"]
        rows.append([e["split"], f"{c['excitation_amplitude']:g} N/m, μ {c['friction_coefficient']:g}, "
                     f"k {c['contact_stiffness'] / 1e8:g}e8", *(pct(e[k]["vs_passive_optimum_pct"]) for k in cols),
                     f"{pct(g['vs_passive_optimum_pct'])} (g {num(g['best_gain'], 2)})",
                     num(e["load_gain"], 2), pct(e["sac_iqm_vs_passive_optimum_pct"]),
                     pct(e["synchronous_modulation_vs_passive_optimum_pct"])])
    inter = [e for e in entries if e["split"] == "interpolation"]
    mean = lambda key: sum(key(e) for e in inter) / len(inter)  # noqa: E731
    rows.append(["interpolation mean", "", *(pct(mean(lambda e, k=k: e[k]["vs_passive_optimum_pct"]))
                                             for k in (*cols, "gain_oracle")),
                 "", pct(mean(lambda e: e["sac_iqm_vs_passive_optimum_pct"])),
                 pct(mean(lambda e: e["synchronous_modulation_vs_passive_optimum_pct"]))])
    return table(["split", "context", "nominal table", "scaled table", "feasible table, scaled",
                  "scaled table, actuator limit scaled too (diagnostic)",
                  "level-adaptive table (blind: estimates the level from the response)",
                  "best fixed gain on the table and its ceiling (oracle)", "its load gain",
                  EARLIER_LABEL,
                  "synchronous law, nominal tuning"], rows)


def context_oracle() -> str:
    d = load(CONTEXT_ORACLE)
    default = load(ENVELOPE)["contexts"]
    rows = []
    for e in d["contexts"]:
        c = e["context"]
        now = context_entry(default, c)["groups"]["sac"]["vs_passive_optimum_pct"]["iqm"]
        rows.append([f"{c['excitation_amplitude']:g} N/m, μ {c['friction_coefficient']:g}, "
                     f"k {c['contact_stiffness'] / 1e8:g}e8", f"{e['passive_optimum_kg']:.3g} kg",
                     pct(e["context_aware_oracle_pct"]), pct(e["context_blind_table_pct"]), pct(e["sac_iqm_pct"]),
                     num(e["sac_gap_to_the_oracle_points"], 1, True), num(e["not_knowing_the_context_points"], 1, True),
                     num(e["learning_leaves_points"], 1, True), pct(now),
                     num(now - e["context_aware_oracle_pct"], 1, True)])
    return table(["context", "its passive optimum", "optimal schedule for the context (oracle, in time)",
                  "nominal table, blind to the context", EARLIER_LABEL, "its gap to the oracle (points)",
                  "of which: not knowing the context", "of which: what learning leaves",
                  f"{DEFAULT_LABEL}, IQM", "its gap to the oracle (points)"], rows)


def identify_contexts(path: str = IDENTIFY) -> str:
    d = load(path)
    oracle = load(CONTEXT_ORACLE)["contexts"]
    rows = []
    for e in d["contexts"]:
        c, err = e["context"], e["largest_estimate_error"]
        try:
            o = context_entry(oracle, c)
        except KeyError:  # the oracle's tables cover the interpolation contexts only
            o = None
        rows.append([e["split"], f"{c['excitation_amplitude']:g} N/m, μ {c['friction_coefficient']:g}, "
                     f"k {c['contact_stiffness'] / 1e8:g}e8",
                     f"{num(100 * err['excitation_amplitude_rel'], 1)} %, {num(err['friction_coefficient_abs'], 3)}, "
                     f"{num(100 * err['contact_stiffness_rel'], 1)} %",
                     bold(pct(e["vs_passive_optimum_pct"]), e["split"] == "interpolation"),
                     pct(e["shifted_vs_passive_optimum_pct"]), pct(e["vs_fixed_design_pct"]),
                     f"{num(e['grid']['band_peak_root_stress_pa'] / 1e6, 1)} / "
                     f"{num(e['passive_optimum_root_stress_pa'] / 1e6, 1)}",
                     pct(e["nominal_table_pct"]), "–" if o is None else pct(o["context_aware_oracle_pct"]),
                     pct(e["sac_iqm_pct"])])
    for split in ("interpolation", "extrapolation"):
        rows.append([f"{split}: mean (worst)", "", "", f"{pct(d[f'{split}_mean_pct'])} ({pct(d[f'{split}_worst_pct'])})",
                     f"{pct(d[f'{split}_shifted_mean_pct'])} ({pct(d[f'{split}_shifted_worst_pct'])})",
                     pct(d[f"{split}_vs_fixed_design_mean_pct"]), "", "", "", ""])
    if d.get("held_out"):
        rows.append([f"{len(d['held_out'])} held-out contexts inside the envelope: mean (worst)", "", "",
                     f"{pct(d['held_out_mean_pct'])} ({pct(d['held_out_worst_pct'])})", "",
                     pct(d["held_out_vs_fixed_design_mean_pct"]), "", "", "", ""])
    return table(["split", "context", "largest error of its estimate over the 20 frequencies: level, μ, stiffness",
                  "identifying table (blind), vs the passive optimum there",
                  f"the same, grid shifted by {d['shift_hz']:g} Hz",
                  f"identifying table vs the fixed design ({d['fixed_design_kg']:.3g} kg)",
                  "its band-peak root stress / the passive optimum's (MPa)",
                  "nominal table, blind", "optimal schedule for the context (oracle)", EARLIER_LABEL], rows)


def identify_contexts_mu_k() -> str:
    """The identifying table of today's default (``identify_lookup_mu_k``) alone."""
    return identify_contexts(IDENTIFY_MU_K)


def identify_contexts_dense() -> str:
    """The identifying table of the session-38 default (``identify_lookup_dense``) alone."""
    return identify_contexts(IDENTIFY_DENSE)


def identify_contexts_low_mu() -> str:
    """The identifying table of today's default (``identify_lookup_low_mu``) alone."""
    return identify_contexts(IDENTIFY_LOW_MU)


def library_choice(path: str = LIBRARY_CHOICE) -> str:
    """A library's choice rules on validation contexts (``benchmarks/library_choice.py``)."""
    d = load(path)

    def row(label, v):
        return [label, pct(v["mean_pct"]), pct(v["worst_pct"]), str(sum(x > -15.0 for x in v["per_context_pct"]))]

    def rule(r):
        down, stiffer, mu = r
        return (f"down {'free' if down is None else num(down, 0)}, stiffer "
                f"{'as softer' if stiffer is None else num(stiffer, 2)}, μ scale {num(mu, 2)}")

    chosen = tuple(d["chosen"]["rule"])
    rows = [row(f"{d['compared']['library']}, its rule ({rule(d['compared']['rule'])})", d["compared"]),
            row(f"{d['library']} with that rule", next(r for r in d["by_rule"] if r["rule"] == d["compared"]["rule"])),
            row(f"**{d['library']}, its rule ({rule(chosen)})**", d["chosen"])]
    rows += [row(f"{d['library']}: {rule(r['rule'])}", r) for r in d["by_rule"][:6]]
    rows.append(row(f"{d['library']}: the best single table per context (an oracle that knows the context)",
                    d["best_table"]))
    return table([f"library and choice rule ({len(d['contexts'])} validation contexts, Sobol seed {d['seed']}; "
                  f"the first rows of {len(d['by_rule'])} tried, by worst context)",
                  "table alone: mean vs each context's passive optimum", "worst context",
                  "contexts above −15 %"], rows)


def library_choice_low_mu() -> str:
    return library_choice(LIBRARY_CHOICE_LOW_MU)


def library_rule() -> str:
    from damper_env.envs.feedforward import LIBRARY_STIFFNESS_FACTOR

    d = load(LIBRARY_RULE)
    rows = []
    for k, v in d["by_factor"].items():
        label = (f"the same both ways ({num(LIBRARY_STIFFNESS_FACTOR, 1)})" if k == "None"
                 else num(float(k), 2) + (" (chosen)" if float(k) == d["chosen_factor"] else ""))
        rows.append([label, pct(v["mean_pct"]), pct(v["worst_pct"])])
    return table([f"factor on a soft table at a stiffer contact ({len(d['contexts'])} validation contexts, "
                  f"Sobol seed {d['seed']}, k < 1e8 N/m)", "table alone: mean vs each context's passive optimum",
                  "worst context"], rows)


def identify_run() -> str:
    """The session-36 default's models (``benchmarks/bounded_residual.py --models`` of them)."""
    return bounded_residual(IDENTIFY_RUN, "session-36 default")


def held_out(path: str = DEFAULT_RUN, previous: tuple = ()) -> str:
    """A bounded_residual.py output's held-out contexts, one row each, and their summary; with
    ``previous`` ((output, label) of other runs on the same contexts) each run's IQM and its table
    alone beside them."""
    d = load(path)
    prevs = [(load(p), label) for p, label in previous]
    for (prev, _), (p, _) in zip(prevs, previous):
        if [e["context"] for e in prev["held_out_contexts"]] != [e["context"] for e in d["held_out_contexts"]]:
            raise ValueError(f"{p} holds other held-out contexts than {path}")
    rows = []
    for k, e in enumerate(d["held_out_contexts"]):
        c, v = e["context"], e["vs_passive_optimum_pct"]
        rows.append([f"{num(c['excitation_amplitude'], 0)} N/m, μ {num(c['friction_coefficient'], 3)}, "
                     f"k {num(c['contact_stiffness'] / 1e8, 2)}e8",
                     bold(f"{pct(v['iqm'])} [{num(v['ci95'][0], 1, True)}, {num(v['ci95'][1], 1, True)}]",
                          v["iqm"] > -15.0 or not e["every_seed_beats_the_passive_optimum"]),
                     pct(v["worst"]), "yes" if e["every_seed_beats_the_passive_optimum"] else "no",
                     pct(e["vs_fixed_design_pct"]["iqm"]), pct(e["table_alone_pct"])]
                    + [x for prev, _ in prevs for x in (pct(prev["held_out_contexts"][k]["vs_passive_optimum_pct"]["iqm"]),
                                                       pct(prev["held_out_contexts"][k]["table_alone_pct"]))])
    m = d["held_out"]
    rows.append([f"mean of the {m['n']} IQMs (largest)", f"{pct(m['mean_iqm_pct'])} ({pct(m['largest_iqm_pct'])})",
                 pct(m["worst_seed_pct"]), f"{m['contexts_every_seed_beats']} of {m['n']}",
                 pct(m["mean_iqm_vs_fixed_design_pct"]), pct(m["table_alone_mean_pct"]) + " (mean)"]
                + [x for prev, _ in prevs for x in (f"{pct(prev['held_out']['mean_iqm_pct'])} "
                                                    f"({pct(prev['held_out']['largest_iqm_pct'])})",
                                                    pct(prev["held_out"]["table_alone_mean_pct"]) + " (mean)")])
    return table([f"held-out context ({d['held_out_from']})",
                  f"SAC default, {len(d['seeds'])} seeds: IQM [95 % CI] vs its passive optimum (bold: above −15 % or a "
                  "seed above the optimum)", "worst seed", "every seed below that optimum", "IQM vs the fixed design",
                  "identifying table alone"] + [x for _, label in prevs for x in (f"{label}, IQM", "its table alone")],
                 rows)


def default_held_out_7() -> str:
    return held_out(DEFAULT_RUN, ((DENSE_RUN, DENSE_RUN_LABEL),))


def default_held_out_17() -> str:
    return held_out(DEFAULT_RUN_17, ((DENSE_RUN_17, DENSE_RUN_LABEL),))


def default_held_out_19() -> str:
    return held_out(DEFAULT_RUN_19, ((DENSE_RUN_19, DENSE_RUN_LABEL),))


def identify_dense_run() -> str:
    """The session-38 default's models (``benchmarks/bounded_residual.py --models`` of them)."""
    return bounded_residual(DENSE_RUN, "session-38 default")


def identify_mu_k_run() -> str:
    """The session-37 default's models (``benchmarks/bounded_residual.py --models`` of them)."""
    return bounded_residual(MU_K_RUN, "session-37 default")


def default_run() -> str:
    """The default run's models (``benchmarks/bounded_residual.py --models`` of them)."""
    return bounded_residual(DEFAULT_RUN, "SAC default")


def half_run(full_paths: tuple = (DENSE_RUN, DENSE_RUN_17, DENSE_RUN_19), half_paths: tuple = HALF_RUN,
             label: str = "session-38 default") -> str:
    """Issue 20's attempt: a default's first 15k decisions against its 30k, seed by seed (the same
    seeds: each 15k run is its 30k run's first half, bit for bit), per context and held-out set."""
    full = [load(p) for p in full_paths]
    half = [load(p) for p in half_paths]
    rows = []

    def row(name, a, b):
        va, vb = a["vs_passive_optimum_pct"], b["vs_passive_optimum_pct"]
        d = np.asarray(a["per_seed_pct"]) - np.asarray(b["per_seed_pct"])
        fails = va["iqm"] > -15.0 or not a["every_seed_beats_the_passive_optimum"]
        return [name, pct(vb["iqm"]), bold(pct(va["iqm"]), fails), num(va["iqm"] - vb["iqm"], 1, True),
                pct(vb["worst"]), bold(pct(va["worst"]), va["worst"] >= 0.0), num(float(d.max()), 1, True),
                str(int((d > 2.0).sum()))]

    for a, b in zip(half[0]["contexts"], full[0]["contexts"]):
        if a["context"] != b["context"]:
            raise ValueError(f"{half_paths[0]} and {full_paths[0]} hold other contexts")
        if a["split"] == "extrapolation":
            continue
        c = a["context"]
        rows.append(row(f"{a['split']}: {c['excitation_amplitude']:g} N/m, μ {c['friction_coefficient']:g}, "
                        f"k {c['contact_stiffness'] / 1e8:g}e8", a, b))
    for a, b in zip(half, full):
        if [e["context"] for e in a["held_out_contexts"]] != [e["context"] for e in b["held_out_contexts"]]:
            raise ValueError("the 15k and 30k outputs hold other held-out contexts")
        for ea, eb in zip(a["held_out_contexts"], b["held_out_contexts"]):
            fails = ea["vs_passive_optimum_pct"]["iqm"] > -15.0 or not ea["every_seed_beats_the_passive_optimum"]
            if fails or not eb["every_seed_beats_the_passive_optimum"]:
                c = ea["context"]
                rows.append(row(f"held-out ({a['held_out_from'].split('/')[-1]}): {num(c['excitation_amplitude'], 0)} "
                                f"N/m, μ {num(c['friction_coefficient'], 3)}, k {num(c['contact_stiffness'] / 1e8, 2)}e8",
                                ea, eb))
        ma, mb = a["held_out"], b["held_out"]
        rows.append([f"held-out ({a['held_out_from'].split('/')[-1]}): mean of the {ma['n']} IQMs (largest)",
                     f"{pct(mb['mean_iqm_pct'])} ({pct(mb['largest_iqm_pct'])})",
                     f"{pct(ma['mean_iqm_pct'])} ({pct(ma['largest_iqm_pct'])})",
                     num(ma["mean_iqm_pct"] - mb["mean_iqm_pct"], 1, True), pct(mb["worst_seed_pct"]),
                     bold(pct(ma["worst_seed_pct"]), ma["worst_seed_pct"] >= 0.0), "",
                     f"every seed below the optimum at {ma['contexts_every_seed_beats']} of {ma['n']}"])
    return table(["context", f"{label}, 30k decisions: IQM vs the passive optimum",
                  "its first 15k decisions: IQM "
                  "(bold: above −15 % or a seed above the optimum)", "change (points)", "worst seed, 30k",
                  "worst seed, 15k", "largest change of one seed (points)", "seeds more than 2 points worse"], rows)


def half_run_low_mu() -> str:
    return half_run((DEFAULT_RUN, DEFAULT_RUN_17, DEFAULT_RUN_19), HALF_RUN_LOW_MU, "today's default")


def residual_gain() -> str:
    """The default with the residual scaled by the table's gain (``residual_gain=True``)."""
    return bounded_residual(RESIDUAL_GAIN, "the default with residual_gain=True")


def bounded_residual(path: str = BOUNDED, label: str = "bounded residual, 60k decisions") -> str:
    d = load(path)
    oracle = load(CONTEXT_ORACLE)["contexts"]
    rows = []
    for e in d["contexts"]:
        c, v = e["context"], e["vs_passive_optimum_pct"]
        rows.append([e["split"], f"{c['excitation_amplitude']:g} N/m, μ {c['friction_coefficient']:g}, "
                     f"k {c['contact_stiffness'] / 1e8:g}e8",
                     bold(f"{pct(v['iqm'])} [{num(v['ci95'][0], 1, True)}, {num(v['ci95'][1], 1, True)}]",
                          e["split"] == "interpolation"),
                     pct(v["worst"]), "yes" if e["every_seed_beats_the_passive_optimum"] else "no",
                     pct(e["vs_fixed_design_pct"]["iqm"]), pct(e["table_alone_pct"]),
                     _oracle_gap(oracle, c, v["iqm"]), pct(e["earlier_default_iqm_pct"])])
    for split in ("interpolation", "extrapolation", "held_out"):
        if split not in d:
            continue
        m = d[split]
        name = f"{m['n']} held-out contexts inside the envelope" if split == "held_out" else split
        rows.append([f"{name}: mean of the IQMs (largest)", "", f"{pct(m['mean_iqm_pct'])} ({pct(m['largest_iqm_pct'])})",
                     pct(m["worst_seed_pct"]), f"{m['contexts_every_seed_beats']} of {m['n']}",
                     pct(m["mean_iqm_vs_fixed_design_pct"]),
                     pct(m["table_alone_mean_pct"]) + " (mean)" if "table_alone_mean_pct" in m else "", "", ""])
    n = d["nominal_48_frequency_grid"]
    rows.append(["nominal, evaluate.py's 48 frequencies", "120 N/m, μ 0.3, k 1e8",
                 f"{pct(n['iqm'])} [{num(n['ci95'][0], 1, True)}, {num(n['ci95'][1], 1, True)}]", pct(n["worst"]),
                 "", "", "", "", ""])
    return table(["split", "context", f"{label}, {len(d['seeds'])} seeds: IQM [95 % CI] vs the passive optimum there",
                  "worst seed", "every seed below that optimum",
                  "IQM vs the fixed design", "identifying table alone (its untrained policy)",
                  "IQM's gap to the context-aware oracle (points)", EARLIER_LABEL], rows)


def _oracle_gap(oracle: list, ctx: dict, iqm: float) -> str:
    """``iqm`` minus the context-aware oracle's band peak there (points), or "–" where there is none."""
    try:
        return num(iqm - context_entry(oracle, ctx)["context_aware_oracle_pct"], 1, True)
    except KeyError:  # the oracle's tables cover the interpolation contexts only
        return "–"


def learning_pilots() -> str:
    d = load(PILOTS23)
    lookup = load(LOOKUP)["grids"]["evaluation"]["nearest"]["vs_passive_reference_pct"]
    names = {"residual_envelope": "residual on the table, across the envelope",
             "residual_nominal": "residual on the table, nominal point",
             "maxblade_nominal": "reward_blades=\"max\", nominal point",
             "lowentropy_nominal": "target entropy −20, nominal point",
             "lowentropy_residual_nominal": "residual on the table, target entropy −20, nominal point",
             "rpl_residual_nominal": "residual on the table, started at it, critic first (ResidualMlpPolicy), "
                                     "target entropy −20, nominal point",
             "rplmax_residual_nominal": "the same with reward_blades=\"max\"",
             "rplmaxslow_residual_nominal": "the same with reward_blades=\"max\", the actor's learning rate ÷ 10",
             "crossq_nominal": "CrossQ (sb3-contrib) in place of SAC, nominal point",
             "tqc_nominal": "TQC (sb3-contrib) in place of SAC, nominal point",
             "rplmax_residual_envelope": "residual on the table, started at it, critic first, reward_blades=\"max\", "
                                         "across the envelope (asymmetric critic)",
             "rplmax_adaptive_envelope": "the same on the level-adaptive table (\"the table alone\": that table)",
             "rplmax_identify_envelope": "the same on the identifying table (\"the table alone\": that table; the "
                                         "action is ignored in its 8 probe cycles)",
             "rplmaxrs1_identify_envelope": "the same with the residual bounded, residual_scale=0.1",
             "rplmaxrs03_identify_envelope": "the same with the residual bounded, residual_scale=0.03",
             "gain_envelope": "the action is the table's gain (feedforward=\"gain_lookup\"), across the envelope "
                              "(the default's configuration otherwise)",
             "gaineffort_envelope": "the same with effort_weight=1 (a cost on the change of the played action)",
             "maxlong_nominal": "reward_blades=\"max\", twice as long, learning rate decaying linearly to 0, "
                                "nominal point",
             "peakmax_nominal": "reward_blades=\"max\", 9 episodes in 10 in the resonance window, nominal point",
             "peakrplmax_residual_nominal": "residual on the table, started at it, critic first, "
                                            "reward_blades=\"max\", 9 episodes in 10 in the resonance window, "
                                            "nominal point"}
    rows = []
    for r in d["runs"].values():
        if "contexts" in r:
            nom = next(c for c in r["contexts"] if c["split"] == "nominal")
            nominal = [pct(nom["vs_passive_optimum_pct"]), pct(nom["table_alone_pct"]), pct(nom["default_same_seed_pct"])]
            inter = [x for x in r["contexts"] if x["split"] == "interpolation"]
            table_mean = sum(x["table_alone_pct"] for x in inter) / len(inter)
            interp = [pct(r["interpolation_mean_pct"]), pct(table_mean), pct(r["default_same_seed_interpolation_mean_pct"]),
                      pct(r["interpolation_worst_pct"])]
        else:
            g = r["nominal_grid"]
            nominal = [pct(g["vs_passive_optimum_pct"]), pct(lookup), pct(g["plain_run_pct"])]
            interp = ["–"] * 4
        ret = r["returns"]
        rows.append([f"{names.get(r['pilot'], r['pilot'])}, seed {r['seed']} ({r['timesteps'] // 1000}k decisions)",
                     *nominal, num(r["nominal_grid"]["band_peak_root_stress_pa"] / 1e6, 1), *interp,
                     " / ".join(num(ret[k], 1) for k in ("passive", "table", "model", "plain_run"))])
    return table(["pilot", "nominal point: the pilot", "the table alone", "plain SAC, same seed",
                  "its band-peak root stress, 48-frequency grid (MPa)",
                  "interpolation contexts, mean: the pilot", "the table alone", "plain SAC, same seed",
                  "the pilot, worst context", "return on its 8 evaluation episodes, its reward: passive / table / "
                  "the pilot / plain SAC"], rows)


def exploration_noise() -> str:
    d = load(NOISE)
    sig = [f"{s:g}" for s in d["sigmas"]]
    rows, sac = [], []
    for r in d["rows"]:
        if r["label"].startswith("SAC nominal-only run"):
            sac.append(r)
            continue
        rows.append(_noise_row(r["label"], [r["noise"][s]["mean_return"] for s in sig],
                               r.get("own_sampling_mean_return"), r.get("actor_std_median")))
    if sac:
        med = [median(r["noise"][s]["mean_return"] for r in sac) for s in sig]
        own = median(r["own_sampling_mean_return"] for r in sac)
        std = [median(col) for col in zip(*(r["actor_std_median"] for r in sac))]
        rows.insert(2, _noise_row(f"SAC, nominal-only run: median of {len(sac)} seeds", med, own, std))
    return table(["policy (its env's reward)", *(f"σ = {s}" for s in sig), "its own sampling",
                  "its actor's σ, median per action entry (mean, 1× cos, 1× sin, 2× cos, 2× sin)"], rows)


def _noise_row(label, means, own, std) -> list[str]:
    return [label, *(num(m, 1) for m in means), "–" if own is None else num(own, 1),
            "–" if std is None else ", ".join(num(x, 3) for x in std)]


def objective_mismatch() -> str:
    d = load(MISMATCH)
    t, s = d["designs"]["table"], d["designs"]["sac_median"]
    rows = []
    for i, f in enumerate(d["frequencies_hz"]):
        rows.append([f"{f:g}", num(t["return"][i], 1), num(s["return"][i], 1),
                     f"{mm(t['steady_tip_left_m'][i], 2)} / {mm(t['steady_tip_right_m'][i], 2)}",
                     f"{mm(s['steady_tip_left_m'][i], 2)} / {mm(s['steady_tip_right_m'][i], 2)}"])
    return table(["f (Hz)", "episode return: lookup table", f"SAC, median of {d['sac_models']} seeds",
                  "steady tip L / R (mm): lookup table", "SAC, median of the seeds"], rows)


def _small_pct(x: float) -> str:
    return f"{x:.1g} %" if 0 < abs(x) < 0.005 else f"{num(x, 2)} %"


def evaluate_screen() -> str:
    b = load(SCREEN)
    big = b["largest_change_pct"]
    reps = b.get("repeats", {})

    def median_of(key):
        runs = reps.get(key, [])
        return f" (median of {', '.join(f'{x:.1f}' for x in runs)} s)" if len(runs) > 1 else ""

    rows = [["wall time of `evaluate.py` (2 workers)", f"{b['summary_wall_time_s']:.1f} s"
             + median_of("summary_wall_time_s"), f"{b['reference_wall_time_s']:.1f} s"],
            ["the same with the interpreter's start", f"{b['wall_time_s']:.1f} s" + median_of("wall_time_s"), ""],
            ["task time (the sum over the tasks)", ", ".join(f"{x:.0f}" for x in reps.get("task_time_s", [])) + " s"
             if reps else "–", ""],
            ["rows compared", str(b["rows_compared"]), ""],
            ["largest change of a band peak", f"{_small_pct(big['band_peak_tip_amplitude_m']['pct'])} "
             f"({big['band_peak_tip_amplitude_m']['row'] or '–'})", ""],
            ["largest change of a band-peak root stress", f"{_small_pct(big['band_peak_root_stress_pa']['pct'])} "
             f"({big['band_peak_root_stress_pa']['row'] or '–'})", ""],
            ["largest change of an in-band RMS tip", f"{_small_pct(big['band_rms_tip_amplitude_m']['pct'])} "
             f"({big['band_rms_tip_amplitude_m']['row'] or '–'})", ""],
            ["frequencies where the scheduled synchronous oracle chose another candidate",
             ", ".join(f"{f:g}" for f in b["scheduled_synchronous_other_candidate_hz"]) or "none", ""]]
    return table(["", "HBM-screened (this machine)", "every candidate marched (docs/results, an earlier machine)"],
                 rows)


def _ctx_label(c: dict) -> str:
    x = c["context"]
    return (f"{num(x['excitation_amplitude'], 0)} N/m, μ {num(x['friction_coefficient'], 2)}, "
            f"k {num(x['contact_stiffness'] / 1e8, 1)}e8")


def _ctx_group(entry: dict, group: str) -> str:
    g = entry["groups"].get(group)
    if g is None:
        return "—"
    v = g["vs_passive_optimum_pct"]
    return f"{pct(v['iqm'])} [{num(v['ci95'][0], 1, True)}, {num(v['ci95'][1], 1, True)}], worst {pct(v['worst'])}"


def _row_pct(entry: dict, name: str) -> str:
    r = next((r for r in entry["rows"] if r["name"] == name), None)
    return "—" if r is None else pct(r["vs_passive_optimum_pct"])


def envelope() -> str:
    """The evaluation across contexts: every context of the grid, vs its own passive optimum."""
    new, earlier, old = load(ENVELOPE), load(ENVELOPE_EARLIER), load(ENVELOPE_NOMINAL_RUN)
    ident = load(ENVELOPE_DENSE_RUN)
    earlier_by = {e["label"]: e for e in earlier["contexts"]}
    old_by = {e["label"]: e for e in old["contexts"]}
    ident_by = {e["label"]: e for e in ident["contexts"]}
    rows = []
    for e in new["contexts"]:
        o = old_by.get(e["label"], {"groups": {}})
        rows.append([_ctx_label(e), e["split"],
                     f"{num(e['passive_optimum_kg'], 3)} kg, {mm(e['passive_optimum_band_peak_m'])} mm",
                     _row_pct(e, "fixed_design"), _row_pct(e, "scheduled_oracle"),
                     _row_pct(e, "synchronous_modulation"), bold(_ctx_group(e, "sac")),
                     _ctx_group(e, "untrained_sac"), _ctx_group(ident_by.get(e["label"], {"groups": {}}), "sac"),
                     _ctx_group(earlier_by.get(e["label"], {"groups": {}}), "sac"),
                     _ctx_group(o, "sac")])
    fixed = num(new["envelope"]["fixed_design_kg"], 3)
    return table(["context (excitation, μ, contact stiffness)", "split", "passive optimum there",
                  f"fixed design ({fixed} kg)", "scheduled passive oracle", "synchronous law (nominal tuning)",
                  f"{DEFAULT_LABEL}: IQM [95 % CI], worst seed", "its untrained networks (the identifying table)",
                  DENSE_RUN_LABEL, "SAC, earlier envelope default (asymmetric critic, no table)",
                  "SAC, nominal-only run"], rows)


def envelope_means() -> str:
    """Means over the contexts of each split of the per-context IQMs (and the fixed design)."""
    new, earlier, old = load(ENVELOPE), load(ENVELOPE_EARLIER), load(ENVELOPE_NOMINAL_RUN)
    ident, mu_k, dense = load(ENVELOPE_IDENTIFY_RUN), load(ENVELOPE_MU_K_RUN), load(ENVELOPE_DENSE_RUN)
    rows = []
    for split in ("interpolation", "extrapolation"):
        for label, summ, group in ((DEFAULT_LABEL, new, "sac"),
                                   ("its untrained networks (the identifying table)", new, "untrained_sac"),
                                   (DENSE_RUN_LABEL, dense, "sac"),
                                   ("its untrained networks (identify_lookup_dense)", dense, "untrained_sac"),
                                   (MU_K_RUN_LABEL, mu_k, "sac"),
                                   ("its untrained networks (identify_lookup_mu_k)", mu_k, "untrained_sac"),
                                   (IDENTIFY_RUN_LABEL, ident, "sac"),
                                   ("SAC, earlier envelope default (asymmetric critic, no table)", earlier, "sac"),
                                   ("SAC, nominal-only run", old, "sac")):
            es = [e for e in summ["contexts"] if e["split"] == split and group in e["groups"]]
            if not es:
                continue
            opt = [e["groups"][group]["vs_passive_optimum_pct"]["iqm"] for e in es]
            fix = [e["groups"][group]["vs_fixed_design_pct"]["iqm"] for e in es]
            worst = max(e["groups"][group]["vs_passive_optimum_pct"]["worst"] for e in es)
            beat = sum(e["groups"][group]["vs_passive_optimum_pct"]["worst"] < 0 for e in es)
            rows.append([split, label, str(len(es)), pct(sum(opt) / len(opt)), pct(max(opt)),
                         pct(sum(fix) / len(fix)), pct(worst), f"{beat} of {len(es)}"])
    return table(["contexts", "design", "n", "mean of the IQMs vs each context's passive optimum",
                  "largest IQM (worst context)", "mean of the IQMs vs the fixed design", "worst seed at any context",
                  "contexts where every seed beats that passive optimum"], rows)


def envelope_pilots() -> str:
    """The single-seed pilots: each one's band peak vs the passive optimum, per context."""
    p = load(PILOTS)
    ctxs = p["contexts"]
    head = ["pilot (seed 0 unless marked; 1 seed, 8 frequencies)"] + [
        f"{num(c['context']['excitation_amplitude'], 0)}, {num(c['context']['friction_coefficient'], 2)}, "
        f"{num(c['context']['contact_stiffness'] / 1e8, 1)}e8" for c in ctxs]
    rows = []
    for j, r in enumerate(ctxs[0]["rows"]):
        rows.append([r["label"]] + [pct(c["rows"][j]["vs_passive_optimum_pct"]) for c in ctxs])
    return table(head, rows)


def contexts_throughput() -> str:
    t = load(THROUGHPUT)
    rows = []
    for key, what in (("sac", "SAC training (1500 decisions after 500 random ones)"),
                      ("env", "the env alone, random actions, resets included")):
        r = t[key]
        rows.append([what, f"{r['median_decisions_per_s']['nominal']:.0f}",
                     f"{r['median_decisions_per_s']['envelope']:.0f}", num(r["median_ratio"], 2)])
    return table(["measure (per-cycle env, default env arguments)", "nominal, decisions/s",
                  "`contexts=\"envelope\"`, decisions/s", "ratio (median of pairs)"], rows)


def cycle() -> str:
    c = load(CYCLE)
    rows = [["one decision, single env through `gymnasium.make` (constant schedule, 23.5 Hz, "
             f"{c['control_steps_per_decision']:.1f} steps of 1 ms)", f"{c['ms_per_decision_median']:.2f} ms", "1"],
            ["the physics it contains alone (`CycleBatch.physics`)", f"{c['physics_ms_per_decision_median']:.2f} ms",
             f"env = **{c['compiled_over_physics']:.2f}×** physics"],
            ["the step-by-step reference (before issue 20: `DamperSim.step` per 1 ms, numpy features)",
             f"{c['reference_ms_per_decision_median']:.2f} ms", f"{c['reference_over_compiled']:.2f}× slower"]]
    for key, label in (("constant_16_envs_23.5Hz", "constant schedule"), ("random_16_envs_23.5Hz", "random schedules")):
        v = c["vector"][key]
        rows.append([f"native vector env vs `SyncVectorEnv`, 16 envs at 23.5 Hz, {label}",
                     f"{thousands(v['native_decisions_per_s'])} vs {thousands(v['sync_decisions_per_s'])} decisions/s",
                     f"**{v['native_over_sync']:.2f}×**"])
    v = c["vector"]["constant_16_envs_22-29Hz"]
    rows.append(["native vector env, 16 envs at 16 frequencies over 22–29 Hz, constant schedule",
                 f"{thousands(v['native_decisions_per_s'])} decisions/s", ""])
    return table(["per-cycle env (`bench_cycle.py --vector`)", "cost", "ratio"], rows)


def training_split() -> str:
    t = load(SPLIT)
    labels = {"updates": "SAC gradient steps (`SAC.train`)", "env_physics": "training env: compiled cycles",
              "env_python": "training env: the rest of its decisions", "model_builds": "a model per new context",
              "settled_starts": "settled starts (2 s warm-ups)", "evaluations": "evaluations (`EvalCallback`)",
              "total": "total"}
    rows = [[labels[k], f"{t['seconds'][k]:.1f} s", f"{t['ms_per_decision'][k]:.2f} ms",
             "" if k == "total" else f"{100 * t['share_of_total'][k]:.0f} %"] for k in labels]
    return table([f"{t['decisions']} decisions of the default run (timers)", "time", "per decision", "share"], rows)


TABLES = {
    "cycle": cycle,
    "training-split": training_split,
    "envelope": envelope,
    "envelope-means": envelope_means,
    "contexts-throughput": contexts_throughput,
    "envelope-pilots": envelope_pilots,
    "baselines": baselines,
    "agents": agents,
    "other-grid": other_grid,
    "dissipative": dissipative,
    "modes": modes,
    "dissipative-convergence": convergence,
    "brake": brake,
    "brake-per-seed": brake_per_seed,
    "brake-convergence": brake_convergence,
    "passive-sweep": passive_sweep,
    "physics": physics,
    "env": env,
    "hbm": hbm,
    "oracle-gap": oracle_gap,
    "lookup-table": lookup_table,
    "lookup-contexts": lookup_contexts,
    "context-oracle": context_oracle,
    "identify-contexts": identify_contexts,
    "identify-contexts-mu-k": identify_contexts_mu_k,
    "library-rule": library_rule,
    "identify-run": identify_run,
    "identify-contexts-dense": identify_contexts_dense,
    "identify-contexts-low-mu": identify_contexts_low_mu,
    "library-choice-low-mu": library_choice_low_mu,
    "identify-dense-run": identify_dense_run,
    "library-choice": library_choice,
    "identify-mu-k-run": identify_mu_k_run,
    "default-held-out": default_held_out_7,
    "default-held-out-17": default_held_out_17,
    "default-held-out-19": default_held_out_19,
    "bounded-residual": bounded_residual,
    "default-run": default_run,
    "residual-gain": residual_gain,
    "half-run": half_run,
    "half-run-low-mu": half_run_low_mu,
    "learning-pilots": learning_pilots,
    "objective-mismatch": objective_mismatch,
    "exploration-noise": exploration_noise,
    "evaluate-screen": evaluate_screen,
}

SOURCES = {
    "cycle": [CYCLE],
    "training-split": [SPLIT],
    "envelope": [ENVELOPE, ENVELOPE_EARLIER, ENVELOPE_NOMINAL_RUN, ENVELOPE_DENSE_RUN],
    "envelope-means": [ENVELOPE, ENVELOPE_EARLIER, ENVELOPE_NOMINAL_RUN, ENVELOPE_IDENTIFY_RUN, ENVELOPE_MU_K_RUN,
                       ENVELOPE_DENSE_RUN],
    "contexts-throughput": [THROUGHPUT],
    "envelope-pilots": [PILOTS],
    "baselines": [SUMMARY],
    "agents": [SUMMARY, VARIANTS],
    "other-grid": [OTHER_GRID],
    "dissipative": [DISSIPATIVE],
    "modes": [SUMMARY, DISSIPATIVE, BRAKE],
    "brake": [BRAKE],
    "brake-per-seed": [BRAKE],
    "brake-convergence": [BRAKE_CONVERGENCE],
    "dissipative-convergence": [CONVERGENCE],
    "passive-sweep": [SUMMARY],
    "physics": [PHYSICS],
    "env": [ENV],
    "hbm": [HBM],
    "oracle-gap": [SCREENED],
    "lookup-table": [LOOKUP],
    "lookup-contexts": [LOOKUP_CONTEXTS],
    "context-oracle": [ENVELOPE, CONTEXT_ORACLE],
    "identify-contexts": [IDENTIFY, CONTEXT_ORACLE],
    "identify-contexts-mu-k": [IDENTIFY_MU_K, CONTEXT_ORACLE],
    "library-rule": [LIBRARY_RULE],
    "identify-run": [IDENTIFY_RUN, CONTEXT_ORACLE],
    "identify-contexts-dense": [IDENTIFY_DENSE, CONTEXT_ORACLE],
    "library-choice": [LIBRARY_CHOICE],
    "identify-mu-k-run": [MU_K_RUN, CONTEXT_ORACLE],
    "default-held-out": [DEFAULT_RUN, DENSE_RUN],
    "default-held-out-17": [DEFAULT_RUN_17, DENSE_RUN_17],
    "default-held-out-19": [DEFAULT_RUN_19, DENSE_RUN_19],
    "identify-dense-run": [DENSE_RUN, CONTEXT_ORACLE],
    "identify-contexts-low-mu": [IDENTIFY_LOW_MU, CONTEXT_ORACLE],
    "library-choice-low-mu": [LIBRARY_CHOICE_LOW_MU],
    "bounded-residual": [BOUNDED, CONTEXT_ORACLE],
    "default-run": [DEFAULT_RUN, CONTEXT_ORACLE],
    "residual-gain": [RESIDUAL_GAIN, CONTEXT_ORACLE],
    "half-run": [DENSE_RUN, DENSE_RUN_17, DENSE_RUN_19, *HALF_RUN],
    "half-run-low-mu": [DEFAULT_RUN, DEFAULT_RUN_17, DEFAULT_RUN_19, *HALF_RUN_LOW_MU],
    "learning-pilots": [PILOTS23, LOOKUP, IDENTIFY],
    "objective-mismatch": [MISMATCH],
    "exploration-noise": [NOISE],
    "evaluate-screen": [SCREEN],
}


# ----------------------------------------------------------------------- README I/O
def generate() -> dict[str, str]:
    """Every table's markdown, by name."""
    load.cache_clear()
    return {name: fn() for name, fn in TABLES.items()}


def readme_tables(text: str) -> dict[str, str]:
    """The marked tables of a README text, by name (a name marked twice raises ``ValueError``)."""
    found: dict[str, str] = {}
    for m in MARK.finditer(text):
        if m["name"] in found:
            raise ValueError(f"table {m['name']!r} is marked twice")
        found[m["name"]] = m["body"]
    return found


def rewrite(text: str, tables: dict[str, str]) -> str:
    """``text`` with each marked table replaced by ``tables[name]``."""

    def sub(m):
        if m["name"] not in tables:
            raise ValueError(f"README marks an unknown table {m['name']!r}; known: {sorted(tables)}")
        return m.group(1) + tables[m["name"]] + m.group(4)

    return MARK.sub(sub, text)


def problems(text: str, tables: dict[str, str] | None = None) -> list[str]:
    """Differences between a README text and the generated tables: missing or unknown
    markers, and a unified diff per table whose body differs. Empty when they agree."""
    tables = generate() if tables is None else tables
    found = readme_tables(text)
    out = [f"table {n!r}: no <!-- table: {n} --> ... <!-- /table --> block in the README" for n in tables
           if n not in found]
    out += [f"table {n!r}: marked in the README but not generated (known: {sorted(tables)})" for n in found
            if n not in tables]
    for n in tables:
        if n in found and found[n] != tables[n]:
            diff = difflib.unified_diff(found[n].splitlines(), tables[n].splitlines(), f"README.md ({n})",
                                        f"generated from {', '.join(SOURCES[n])}", lineterm="")
            out.append("\n".join(diff))
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    mode = ap.add_mutually_exclusive_group(required=True)
    mode.add_argument("--check", action="store_true", help="exit 1 with a diff when a README table differs")
    mode.add_argument("--write", action="store_true", help="rewrite the marked tables in the README")
    ap.add_argument("--readme", default=str(README), help="the README to check or rewrite (default: %(default)s)")
    args = ap.parse_args(argv)
    path = Path(args.readme)
    text = path.read_text()
    tables = generate()
    if args.write:
        new = rewrite(text, tables)
        missing = [n for n in tables if n not in readme_tables(new)]
        if new != text:
            path.write_text(new)
        print(f"{path}: {'rewrote' if new != text else 'unchanged,'} {len(tables) - len(missing)} tables"
              + (f"; not marked in the README: {', '.join(missing)}" if missing else ""))
        return 1 if missing else 0
    bad = problems(text, tables)
    for p in bad:
        print(p)
    if bad:
        print(f"{path}: {len(bad)} table(s) differ from the result files; run python -m agents.readme_tables --write")
        return 1
    print(f"{path}: all {len(tables)} tables match the result files")
    return 0


if __name__ == "__main__":
    sys.exit(main())
