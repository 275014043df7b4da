"""The optimal periodic schedule at contexts other than the nominal one (issue 23, item 1),
and the default agents' gap to it split in two.

    python benchmarks/context_oracle.py --build   # the HBM searches: about 20-40 min per context on one core,
                                                  # those without a table, two at a time
    python benchmarks/context_oracle.py           # plays the stored tables in time (about 30 s)

``--build`` runs ``agents.schedule_oracle.build_table`` (the optimal_periodic_schedule
oracle's search) in each context's physics at the 20 frequencies of the envelope
evaluation's grid (``context_frequency_grid``), one process per context, and writes
``benchmarks/context_oracle/<label>.json``. Without it, the stored tables are played open
loop in time at their contexts (``evaluate_schedule_table``; 3 s runs, the last 1 s, as
``evaluate.py --contexts``), beside the nominal lookup table played at the same context (the
context-blind table of ``benchmarks/lookup_contexts.py``). Against each context's passive
optimum and the default agents' IQM there (both read from
``docs/results/envelope/summary.json``), the agents' gap to the context-aware oracle is split
into what not knowing the context costs a table (the blind table minus the oracle) and what
learning leaves beyond that (the agents minus the blind table; negative where they beat it).
"""

from __future__ import annotations

import argparse
import json
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

from agents.evaluation import EvalSettings
from agents.evaluation.context_report import context_entry, earlier_default_iqm
from agents.evaluation.contexts import CONTEXT_GRID, context_frequency_grid
from agents.evaluation.models import evaluate_lookup_table, evaluate_schedule_table
from agents.schedule_oracle import LOOKUP_PATH, build_table, load_table
from agents.schedule_oracle import context_env_kwargs as hbm_kwargs
from agents.schedule_oracle import table_label as label_of

ROOT = Path(__file__).resolve().parents[1]
TABLES = ROOT / "benchmarks" / "context_oracle"
ENVELOPE = ROOT / "docs" / "results" / "envelope" / "summary.json"


#: (label, context): the interpolation contexts of the envelope grid, in the order searched:
#: first where the context-blind table is worst inside the envelope and the high-excitation
#: edge where it does well, then the others, those where the agents lose to the passive
#: optimum or to the blind table first. ``--build`` searches the contexts without a finished
#: table, two at a time, and resumes an interrupted one from its part files.
_ORDER = ((45.0, 0.5), (180.0, 0.3), (60.0, 0.3), (90.0, 0.55), (120.0, 0.45), (170.0, 0.27), (120.0, 0.3))
CONTEXTS = tuple((label_of(c), c) for c in sorted(
    (c for c, split in CONTEXT_GRID if split == "interpolation"),
    key=lambda c: (_ORDER.index((c["excitation_amplitude"], c["friction_coefficient"])), c["contact_stiffness"])))


def _build(label: str, ctx: dict) -> float:
    f, _ = context_frequency_grid()
    out = TABLES / f"{label}.json"
    resume = any(TABLES.glob(f"{label}.json.*part*"))
    return build_table(hbm_kwargs(ctx), [float(x) for x in f], 1, out, resume=resume)["wall_time_s"]


def build(workers: int = 2) -> None:
    TABLES.mkdir(exist_ok=True)
    todo = [(label, ctx) for label, ctx in CONTEXTS if not (TABLES / f"{label}.json").exists()]
    with ProcessPoolExecutor(max(1, min(workers, len(todo)))) as pool:
        futs = {label: pool.submit(_build, label, ctx) for label, ctx in todo}
        for label, fu in futs.items():
            print(f"{label}: {fu.result()} s", flush=True)



def _pct(x: float, ref: float) -> float:
    return 100.0 * (x / ref - 1.0)


def play(out_path: Path) -> dict:
    t0 = time.time()
    f, b = context_frequency_grid()
    committed = json.loads(ENVELOPE.read_text())["contexts"]
    blind = load_table(LOOKUP_PATH)
    out = {"frequencies_hz": [float(x) for x in f], "contexts": []}
    for label, ctx in CONTEXTS:
        path = TABLES / f"{label}.json"
        if not path.exists():
            print(f"{label}: no table yet (python benchmarks/context_oracle.py --build)")
            continue
        c = context_entry(committed, ctx)
        ref = c["passive_optimum_band_peak_m"]
        kw = {"contexts": ctx}
        aware = evaluate_schedule_table(load_table(path), f, b, EvalSettings(), kw)
        table_blind = evaluate_lookup_table(blind, f, b, EvalSettings(), kw, source=LOOKUP_PATH.name)
        sac = earlier_default_iqm(ROOT, ctx)
        e = {"label": label, "context": ctx, "table": str(path.relative_to(ROOT)),
             "table_build_s": json.loads(path.read_text())["wall_time_s"],
             "passive_optimum_kg": c["passive_optimum_kg"], "passive_optimum_band_peak_m": ref,
             "context_aware_oracle_pct": _pct(aware.band_peak, ref), "context_aware_oracle_m": aware.band_peak,
             "context_blind_table_pct": _pct(table_blind.band_peak, ref), "sac_iqm_pct": sac}
        e["not_knowing_the_context_points"] = e["context_blind_table_pct"] - e["context_aware_oracle_pct"]
        e["learning_leaves_points"] = sac - e["context_blind_table_pct"]
        e["sac_gap_to_the_oracle_points"] = sac - e["context_aware_oracle_pct"]
        out["contexts"].append(e)
        print(f"{label}: oracle {e['context_aware_oracle_pct']:+.1f} %, blind table {e['context_blind_table_pct']:+.1f} %, "
              f"SAC IQM {sac:+.1f} %", flush=True)
    out["wall_time_s"] = round(time.time() - t0, 1)
    out_path.write_text(json.dumps(out, indent=1))
    print(f"wrote {out_path}")
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=(__doc__ or "").strip().splitlines()[0])
    ap.add_argument("--build", action="store_true", help="run the HBM searches (long) instead of playing the tables")
    ap.add_argument("--workers", type=int, default=2, help="contexts searched at once, one process each")
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "results_context_oracle.json"))
    args = ap.parse_args(argv)
    if args.build:
        build(args.workers)
    else:
        play(Path(args.out))


if __name__ == "__main__":
    main()
