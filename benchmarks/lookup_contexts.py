"""The lookup-table controller across the operating envelope: the nominal table played at
each context of ``--contexts envelope``, and the same table with its loads scaled to the
context.

    python benchmarks/lookup_contexts.py [--out benchmarks/results_lookup_contexts.json]   # about 2-3 min

At each context of ``agents.evaluation.contexts.CONTEXT_GRID``, on its frequency grid
(22.5-25 Hz) and protocol (3 s runs, the last 1 s, ``EvalSettings()``), in the per-cycle
env with the context's single values:

* ``nominal table``: ``damper_env/envs/data/lookup_schedules.json`` (built at the nominal point) as it is:
  what the table costs where the context is not the one it was built for;
* ``scaled table``: every load of it (mean and harmonics) times (A / 120 N/m) (0.3 / mu), the
  context's excitation level A and friction coefficient mu against the nominal ones. The
  optimal passive load grows as excitation over mu (the envelope's reasoning), and with
  gravity off the response is homogeneous in (load, excitation); this controller knows A
  and mu, which the agents do not, and ignores the contact stiffness;
* ``feasible scaled table``: the same, scaled from a table that the actuator plays unclipped
  (``damper_env.envs.feedforward.feasible_schedule`` of each entry: its waveform brought inside
  the actuator's [0, max_load]). Homogeneity holds for a schedule the actuator does not clip:
  the table's entries whose waveform leaves the range (``saturated_entries``) are played
  clipped at the nominal level, and scaled by a gain below 1 they are no longer clipped and
  play another waveform. The feasible table scaled by a gain of at most 1 plays the scaled
  waveform (above 1 it is clipped again);
* ``limit scaled table`` (a diagnostic, not a controller of this actuator): the scaled table
  played by an actuator whose max_load is scaled by the same gain (``physics={"actuator":
  {"max_load": ...}}``), so that its clipped waveform is the image of the nominal one. Where only
  the excitation differs from the nominal context it reproduces the nominal response times the
  gain, up to gravity and the settled start (``tests/envs/test_contexts.py`` checks the exact
  case, gravity off);
* ``adaptive table``: ``feedforward="adaptive_lookup"`` with the zero residual, a controller
  blind to the context like the nominal table: every 8 cycles it estimates the excitation level
  from the larger blade's 1x response, through a calibration of the table at the nominal point
  (``python -m agents.level_calibration``), and scales the table's loads and its own ceiling
  of the command by the estimate, at most 1 (``damper_env.envs.feedforward.LevelAdaptiveTable``).

Each band peak is given against that context's passive optimum (re-sized for it) and beside
the default agents' IQM and the tuned synchronous law there, all read from
``docs/results/envelope/summary.json`` (not recomputed).
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

from agents.evaluation import EvalSettings
from agents.evaluation.context_report import context_entry, earlier_default_iqm
from agents.evaluation.contexts import CONTEXT_GRID, context_frequency_grid
from agents.evaluation.models import evaluate_lookup_table
from agents.evaluation.protocol import scenario_for
from agents.evaluation.rollouts import evaluate_cycle_policy
from agents.policies import ConstantPolicy
from agents.schedule_oracle import LOOKUP_PATH, load_table
from damper_env.envs.contexts import nominal_context
from damper_env.envs.feedforward import feasible_schedule, schedule_waveform
from damper_env.envs.per_cycle import SemiActiveDamperCycleEnv

ROOT = Path(__file__).resolve().parents[1]
ENVELOPE = ROOT / "docs" / "results" / "envelope" / "summary.json"


def scaled(table: dict, gain: float) -> dict:
    return {f: {"mean": s["mean"] * gain, "cos": [c * gain for c in s.get("cos", [])],
                "sin": [x * gain for x in s.get("sin", [])]} for f, s in table.items()}



def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=(__doc__ or "").strip().splitlines()[0])
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "results_lookup_contexts.json"))
    args = ap.parse_args(argv)
    t0 = time.time()
    table = load_table(LOOKUP_PATH)
    max_load = scenario_for({}).actuator.max_load
    feasible = {fq: feasible_schedule(s, max_load) for fq, s in table.items()}
    nominal = nominal_context(scenario_for({}))
    f, b = context_frequency_grid()
    committed = json.loads(ENVELOPE.read_text())["contexts"]
    zero = np.zeros(SemiActiveDamperCycleEnv().action_space.shape)  # the adaptive table's zero residual
    saturated = []
    for fq, s in table.items():
        p = schedule_waveform(s)[1]
        if p.min() < 0.0 or p.max() > max_load:
            saturated.append({"frequency_hz": fq, "min_load_n": float(p.min()), "max_load_n": float(p.max())})
    out = {"table": LOOKUP_PATH.name, "max_load_n": max_load, "saturated_entries": saturated,
           "frequencies_hz": [float(x) for x in f], "contexts": []}
    for ctx, split in CONTEXT_GRID:
        c = context_entry(committed, ctx)
        rows = {r["name"]: r for r in c["rows"]}
        ref = c["passive_optimum_band_peak_m"]
        gain = (ctx["excitation_amplitude"] / nominal["excitation_amplitude"]) * (
            nominal["friction_coefficient"] / ctx["friction_coefficient"])
        entry = {"context": ctx, "split": split, "passive_optimum_kg": c["passive_optimum_kg"],
                 "passive_optimum_band_peak_m": ref, "load_gain": gain,
                 "sac_iqm_vs_passive_optimum_pct": earlier_default_iqm(ROOT, ctx),
                 "synchronous_modulation_vs_passive_optimum_pct": rows["synchronous_modulation"][
                     "vs_passive_optimum_pct"]}
        limit = {"contexts": ctx, "physics": {"actuator": {"max_load": max_load * gain}}}
        for name, tab, kw in (("nominal_table", table, {"contexts": ctx}),
                              ("scaled_table", scaled(table, gain), {"contexts": ctx}),
                              ("feasible_scaled_table", scaled(feasible, gain), {"contexts": ctx}),
                              ("limit_scaled_table", scaled(table, gain), limit)):
            fr = evaluate_lookup_table(tab, f, b, EvalSettings(), kw, source=LOOKUP_PATH.name)
            entry[name] = {"band_peak_m": fr.band_peak, "peak_frequency_hz": fr.peak_frequency,
                           "vs_passive_optimum_pct": 100.0 * (fr.band_peak / ref - 1.0),
                           "tip_amplitude_m": [float(x) for x in fr.tip_amplitude]}
        fr = evaluate_cycle_policy(ConstantPolicy(zero), f, b, EvalSettings(),
                                   {"contexts": ctx, "feedforward": "adaptive_lookup"}, name="adaptive_table")
        entry["adaptive_table"] = {"band_peak_m": fr.band_peak, "peak_frequency_hz": fr.peak_frequency,
                                   "vs_passive_optimum_pct": 100.0 * (fr.band_peak / ref - 1.0),
                                   "tip_amplitude_m": [float(x) for x in fr.tip_amplitude]}
        out["contexts"].append(entry)
        print(f"{split:13s} {ctx}: nominal table {entry['nominal_table']['vs_passive_optimum_pct']:+.1f} %, scaled "
              f"{entry['scaled_table']['vs_passive_optimum_pct']:+.1f} %, feasible scaled "
              f"{entry['feasible_scaled_table']['vs_passive_optimum_pct']:+.1f} %, limit scaled "
              f"{entry['limit_scaled_table']['vs_passive_optimum_pct']:+.1f} %, adaptive "
              f"{entry['adaptive_table']['vs_passive_optimum_pct']:+.1f} %, SAC IQM "
              f"{entry['sac_iqm_vs_passive_optimum_pct']:+.1f} %", flush=True)
    out["wall_time_s"] = round(time.time() - t0, 1)
    Path(args.out).write_text(json.dumps(out, indent=1))
    print(f"wrote {args.out} in {out['wall_time_s']} s")
    return out


if __name__ == "__main__":
    main()
