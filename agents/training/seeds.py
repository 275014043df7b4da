"""Many seeds of one configuration, each a Ray task (``agents.parallel.run_tasks``)."""

from __future__ import annotations

import datetime as _dt
import json
import sys
import time
from pathlib import Path

from .. import parallel
from .envs import DEFAULT_ENV_ID
from .run import check_config, train_one

__all__ = ["train_seed_task", "SEED_TASK", "train_many"]


def train_seed_task(**kwargs) -> str:
    """The Ray task of ``train.py --seeds``: :func:`train_one`, returning the run folder as a string."""
    return str(train_one(**kwargs))


#: What train_many runs for each seed (looked up at call time, so a test can replace it).
SEED_TASK = train_seed_task


def train_many(seeds, *, address: str | None = None, cpus_per_seed: float = 1, **kwargs) -> dict:
    """Train every seed as a Ray task (:func:`agents.parallel.run_tasks`); returns the summary.

    The configuration is checked once in the driver before Ray starts. The summary (also
    written to ``{log_dir}/{algo}/seeds_summary_{timestamp}.json``) has one entry per seed:
    label, seed, status ('ok', 'failed', 'interrupted'), run folder, wall time, error.
    """
    seeds = list(seeds)
    log_dir = Path(kwargs.pop("log_dir", "logs")).resolve()  # tasks may run in another working directory
    algo = kwargs.get("algo", "sac")
    check_config(seed=seeds[0], log_dir=log_dir, **kwargs)
    kwargs["progress"] = False  # progress bars of parallel tasks would interleave
    kwargs.setdefault("command", list(sys.argv))
    stamp = _dt.datetime.now().strftime("%Y%m%d-%H%M%S")
    t0 = time.time()
    results = parallel.run_tasks(SEED_TASK, [dict(kwargs, seed=s, log_dir=str(log_dir)) for s in seeds],
                                 address=address, num_cpus=cpus_per_seed, labels=[f"seed{s}" for s in seeds])
    summary = {
        "algo": algo,
        "env_id": kwargs.get("env_id", DEFAULT_ENV_ID),
        "started": stamp,
        "ray_address": address,
        "cpus_per_seed": cpus_per_seed,
        "wall_time_s": round(time.time() - t0, 1),
        "command": kwargs["command"],
        "seeds": [{"seed": s, "label": r.label, "status": r.status, "run_dir": r.value,
                   "wall_time_s": None if r.wall_time_s is None else round(r.wall_time_s, 1),
                   "node": r.node, "error": r.error} for s, r in zip(seeds, results)],
    }
    out = log_dir / algo / f"seeds_summary_{stamp}.json"
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(summary, indent=1))
    summary["path"] = str(out)
    _print_summary(summary, out)
    return summary


def _print_summary(summary: dict, out: Path) -> None:
    print(f"\n{len(summary['seeds'])} seeds in {summary['wall_time_s']:.1f} s:")
    for e in summary["seeds"]:
        wall = "-" if e["wall_time_s"] is None else f"{e['wall_time_s']:.1f} s"
        print(f"  seed {e['seed']:>4}  {e['status']:<11}  {wall:>9}  {e['run_dir'] or '(no run folder)'}")
        if e["error"]:
            print("        " + e["error"].strip().splitlines()[-1])
    print(f"summary in {out}")
