"""The ``optimal_periodic_schedule`` oracle's table: the best (mean, 1x, 2x) load schedule at
each frequency of the evaluation grid, found by HBM (``damper_env.hbm.oracle``).

    python -m agents.schedule_oracle                 # the default physics, 2 processes
    python -m agents.schedule_oracle --workers 1 --out /tmp/table.json
    python -m agents.schedule_oracle --lookup        # the lookup-table controller's table
    python -m agents.schedule_oracle --library       # the tables of feedforward="identify_lookup" (LIBRARY_CONTEXTS)

The search is too slow for every ``evaluate.py`` (15-150 s of HBM solves per frequency),
so it is run once per physics, as the classical laws are tuned once (``agents.tuning``),
and ``evaluate.py`` plays the stored schedules in time: the row it reports is the time
march, the HBM only proposes. The frequencies are solved in legs that walk away from the
resonance (``LEGS``); each frequency starts Powell from the oracle's default starts and
from the neighbouring frequency's optimum (a continuation of the optimum), except far from
the resonance, where the response is small and the contacts open (slow solves), which
keep the neighbour, the passive load and the tuned synchronous law only. Each leg writes
its rows after every frequency (``*.part`` files), so an interrupted run keeps what it
found and ``--resume`` goes on from there.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

from damper_env.envs.feedforward import LIBRARY_DIR, LOOKUP_TABLE_PATH, load_schedule_table

__all__ = ["TABLE_PATH", "LOOKUP_PATH", "LOOKUP_FREQUENCIES", "LIBRARY_CONTEXTS", "hbm_arguments", "load_table",
           "table_physics", "table_path_for", "table_label", "context_env_kwargs", "build_table", "build_library",
           "main"]

TABLE_PATH = Path(__file__).with_name("optimal_schedules.json")
#: the same search at frequencies disjoint from the evaluation grid: the table of the
#: lookup-table controller (``agents.policies.ScheduleTablePolicy``, the optimal_schedule_table row)
#: (in the env package: ``feedforward="lookup"`` of the per-cycle env plays it, ``damper_env.envs.feedforward``)
LOOKUP_PATH = LOOKUP_TABLE_PATH
#: its frequencies (Hz): between the evaluation grid's, 0.1 Hz apart through the resonance
LOOKUP_FREQUENCIES = (21.75, 22.1, 22.3, 22.5, 22.7, 22.85, *(round(22.95 + 0.1 * i, 2) for i in range(17)), 24.7,
                      24.9, 25.3, 26.1, 27.3, 28.5, 29.25)
#: frequencies (Hz) within which every default start is used, beyond only three
FULL_SEARCH = (22.0, 25.0)


def hbm_arguments(env_kwargs: dict) -> dict:
    """The ``damper_env.hbm`` arguments (damper_mass, excitation_amplitude, physics) of env kwargs."""
    kw = env_kwargs or {}
    unknown = set(kw) - {"damper_mass", "excitation_amplitude", "physics"}
    if unknown:
        raise ValueError(f"env_kwargs {sorted(unknown)} have no HBM counterpart; the schedule oracle takes "
                         "damper_mass, excitation_amplitude and physics only")
    return {"damper_mass": kw.get("damper_mass", 0.2), "excitation_amplitude": kw.get("excitation_amplitude"),
            "physics": kw.get("physics")}


def _vector(s: dict) -> list:
    c, si = list(s["cos"]) + [0.0, 0.0], list(s["sin"]) + [0.0, 0.0]
    return [float(s["mean"]), c[0], si[0], c[1], si[1]]


def _leg(freqs, env_kwargs, out_path, lock_name, prev=None):
    """Solve ``freqs`` in order, each from its neighbour's optimum (the first from ``prev``, a
    schedule vector, if given); returns the rows."""
    from damper_env.hbm.oracle import _TUNED, default_starts, optimal_periodic_schedule
    from damper_env.hbm.solver import _scenario, _statics

    hk = hbm_arguments(env_kwargs)
    fc = _statics(_scenario(hk["damper_mass"], hk["excitation_amplitude"], hk["physics"], True)).f_c
    n0, a, phi = _TUNED
    rows = []
    for f in freqs:
        t0 = time.perf_counter()
        full = FULL_SEARCH[0] <= f <= FULL_SEARCH[1]
        starts = None if full else [[fc, 0, 0, 0, 0], [n0, a * math.cos(phi), -a * math.sin(phi), 0, 0]]
        if prev is not None:
            if starts is None:
                starts = default_starts(fc)
            starts = starts + [prev]
        r = optimal_periodic_schedule(f, starts=starts, verify=False, **hk)
        prev = _vector(r.schedule)
        row = {"frequency_hz": float(f), "schedule_N": r.schedule,
               "hbm_tip_amplitude_mm": [float(x) * 1e3 for x in r.hbm_tip_amplitude],
               "hbm_objective_mm": r.hbm_objective * 1e3, "passive_hbm_mm": r.passive_hbm_tip_amplitude * 1e3,
               "starts": len(r.starts), "winning_start": int(np.argmin([s[2] for s in r.starts])),
               "evaluations": r.evaluations, "wall_time_s": round(time.perf_counter() - t0, 1)}
        rows.append(row)
        Path(f"{out_path}.{lock_name}.part").write_text(json.dumps(rows, indent=1))
        print(f"{f:6.2f} Hz: {row['hbm_objective_mm']:.4f} mm (passive {row['passive_hbm_mm']:.4f}), "
              f"{r.evaluations} solves, {row['wall_time_s']} s", flush=True)
    return rows


def _legs(freqs, workers: int):
    """Legs of the frequencies that walk away from the resonance, about equal in cost."""
    f = np.sort(np.asarray(freqs, float))
    down = list(f[f <= 23.6][::-1])
    up = list(f[f > 23.6])
    if workers == 1:
        return [down + up]
    # the far upper frequencies (slow, open contacts) go after the lower leg
    split = int(np.searchsorted(up, 26.9))
    return [down + up[split:][::-1], up[:split]]


def _done_rows(out) -> list:
    """The rows of an interrupted run's part files next to ``out``."""
    rows = []
    for p in sorted(Path(out).parent.glob(Path(out).name + ".*.part")):
        rows += json.loads(p.read_text())
    return rows


def build_table(env_kwargs=None, frequencies=None, workers: int = 2, out=TABLE_PATH, resume: bool = False) -> dict:
    """Search every frequency (default: the evaluation grid) and write the table to ``out``.
    ``resume``: keep the frequencies an interrupted run wrote to its part files, and start
    each new leg from the nearest one's optimum."""
    from damper_env.hbm.design import evaluation_grid

    env_kwargs = dict(env_kwargs or {})
    hbm_arguments(env_kwargs)
    freqs = evaluation_grid()[0] if frequencies is None else np.asarray(frequencies, float)
    t0 = time.perf_counter()
    done = _done_rows(out) if resume else []
    seen = {r["frequency_hz"] for r in done}
    todo = [float(f) for f in freqs if float(f) not in seen]
    if done:  # contiguous runs of what is left, each walking away from its nearest solved frequency
        gap = lambda f: min(abs(f - r["frequency_hz"]) for r in done)  # noqa: E731
        legs = [list(c) for c in np.array_split(np.sort(todo), workers) if c.size]
        legs = [leg[::-1] if gap(leg[-1]) < gap(leg[0]) else leg for leg in legs]
    else:
        legs = [leg for leg in _legs(todo, workers) if leg]

    def start(leg):
        if not done:
            return None
        near = min(done, key=lambda r: abs(r["frequency_hz"] - leg[0]))
        return _vector(near["schedule_N"])

    tag = f"r{len(done)}" if resume else ""
    if len(legs) <= 1:
        rows = _leg(legs[0], env_kwargs, out, tag + "0", start(legs[0])) if legs else []
    else:
        with ProcessPoolExecutor(len(legs)) as pool:
            futs = [pool.submit(_leg, leg, env_kwargs, out, f"{tag}{i}", start(leg)) for i, leg in enumerate(legs)]
            rows = [r for fu in futs for r in fu.result()]
    rows = sorted(done + rows, key=lambda r: r["frequency_hz"])
    table = {"env_kwargs": env_kwargs,
             "method": "damper_env.hbm.oracle.optimal_periodic_schedule (bounded Powell over HBM solves, worst "
                       "over a stuck face's sliders), from its default starts and the neighbouring frequency's "
                       f"optimum; outside {FULL_SEARCH[0]}-{FULL_SEARCH[1]} Hz from the neighbour, the passive load "
                       "and the tuned synchronous law only",
             "frequencies_hz": [r["frequency_hz"] for r in rows], "rows": rows,
             "wall_time_s": round(time.perf_counter() - t0 + sum(r["wall_time_s"] for r in done) / max(1, workers),
                                  1)}
    Path(out).write_text(json.dumps(table, indent=1))
    for p in Path(out).parent.glob(Path(out).name + ".*.part"):
        p.unlink()
    return table


def load_table(path=TABLE_PATH) -> dict:
    """{frequency Hz: schedule dict} of a table file."""
    return load_schedule_table(path)


def table_physics(path) -> dict:
    """The env kwargs (physics) a table file was built in."""
    return json.loads(Path(path).read_text()).get("env_kwargs") or {}


def table_path_for(env_kwargs) -> Path | None:
    """The ``agents/optimal_schedules*.json`` built in the physics of ``env_kwargs``, or None."""
    from .evaluation.models import physics_identity

    want = physics_identity(env_kwargs or {})
    for p in sorted(TABLE_PATH.parent.glob("optimal_schedules*.json")):
        if physics_identity(table_physics(p)) == want:
            return p
    return None


#: the contexts of the identifying tables' libraries (``damper_env.envs.feedforward.LIBRARIES``;
#: the nominal lookup table is their first entry): mu across the envelope at its top excitation level
#: and k = 1e8 N/m (``identify_lookup``), and at k = 0.5e8 N/m too (``identify_lookup_mu_k``), and
#: mu 0.38 at 0.5e8 N/m and mu 0.3-0.6 at 2e8 N/m (``identify_lookup_dense``),
#: from which every lower level is reached exactly by scaling down (homogeneity), none of them a
#: context of the envelope evaluation's grid. Each is searched at the 20 frequencies of that grid's
#: ``context_frequency_grid`` (so the library's own entries sit on it; ``benchmarks/identify_contexts.py``
#: also plays a grid shifted off them).
LIBRARY_CONTEXTS = tuple({"excitation_amplitude": 200.0, "friction_coefficient": mu, "contact_stiffness": k}
                         for k, mus in ((1.0e8, (0.3, 0.4, 0.5, 0.6)), (0.5e8, (0.3, 0.45, 0.6)), (0.5e8, (0.38,)),
                                        (2.0e8, (0.3, 0.45, 0.6)), (1.0e8, (0.25,)), (0.5e8, (0.25,)),
                                        (2.0e8, (0.25,))) for mu in mus)


def table_label(ctx: dict) -> str:
    """A context table's file name (the library's, ``benchmarks/context_oracle``'s): ``a200_mu040_k1.0e8``."""
    return (f"a{ctx['excitation_amplitude']:g}_mu{round(100 * ctx['friction_coefficient']):03d}_"
            f"k{ctx['contact_stiffness']:.1e}".replace("e+0", "e"))


def context_env_kwargs(ctx: dict) -> dict:
    """The schedule oracle's env_kwargs of a context (its excitation, mu and stiffness)."""
    k = ctx["contact_stiffness"]
    return {"excitation_amplitude": ctx["excitation_amplitude"],
            "physics": {"damper": {"friction_coefficient": ctx["friction_coefficient"], "normal_stiffness": k,
                                   "tangential_stiffness": k}}}


def _library_table(ctx: dict) -> str:
    from agents.evaluation.contexts import context_frequency_grid

    out = LIBRARY_DIR / f"{table_label(ctx)}.json"
    resume = any(LIBRARY_DIR.glob(f"{out.name}.*part*"))
    t = build_table(context_env_kwargs(ctx), [float(f) for f in context_frequency_grid()[0]], 1, out, resume=resume)
    t["context"] = dict(ctx)
    out.write_text(json.dumps(t, indent=1))
    return str(out)


def build_library(workers: int = 2) -> None:
    """Search every context of ``LIBRARY_CONTEXTS`` without a table yet, one process each."""
    LIBRARY_DIR.mkdir(exist_ok=True)
    todo = [c for c in LIBRARY_CONTEXTS if not (LIBRARY_DIR / f"{table_label(c)}.json").exists()]
    if not todo:
        return
    with ProcessPoolExecutor(min(workers, len(todo))) as pool:
        for path in pool.map(_library_table, todo):
            print(f"wrote {path}", flush=True)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m agents.schedule_oracle", description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=str(TABLE_PATH), help="where to write the table (default: %(default)s)")
    ap.add_argument("--workers", type=int, default=2, choices=(1, 2), help="processes (default: %(default)s)")
    ap.add_argument("--frequencies", type=float, nargs="+", default=None, help="Hz (default: the evaluation grid)")
    ap.add_argument("--lookup", action="store_true",
                    help=f"the lookup-table controller's table: LOOKUP_FREQUENCIES, written to {LOOKUP_PATH.name} "
                         "unless --out is given")
    ap.add_argument("--resume", action="store_true",
                    help="keep the frequencies an interrupted run saved (its .part files next to --out)")
    ap.add_argument("--library", action="store_true",
                    help=f"the identifying table's library: LIBRARY_CONTEXTS, one process each, into {LIBRARY_DIR}")
    args = ap.parse_args(argv)
    if args.library:
        if args.lookup or args.frequencies is not None or args.out != str(TABLE_PATH):
            ap.error("--library writes its own tables (LIBRARY_CONTEXTS); drop --lookup, --frequencies and --out")
        build_library(args.workers)
        return 0
    if args.lookup:
        if args.frequencies is not None:
            ap.error("--lookup takes its own frequencies (LOOKUP_FREQUENCIES); drop --frequencies")
        args.frequencies = list(LOOKUP_FREQUENCIES)
        if args.out == str(TABLE_PATH):
            args.out = str(LOOKUP_PATH)
    t = build_table({}, args.frequencies, args.workers, args.out, args.resume)
    print(f"wrote {args.out}: {len(t['rows'])} frequencies in {t['wall_time_s']} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
