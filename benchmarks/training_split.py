"""Where the time of the default training run goes: updates, env physics, context model builds,
settled starts and evaluations, from a profiled short run of the default configuration.

    python benchmarks/training_split.py [--decisions 4000] [--n-envs 1] [--out benchmarks/results_training_split.json]

``python train.py --algo sac``'s configuration (``agents/hyperparams/sac.yml``: the per-cycle
env across the envelope, SAC, one torch thread), trained for ``--decisions`` decisions under
``cProfile`` in this process (its own log folder in a temporary directory), with one
evaluation every half of the run (the default run evaluates every 3000 of its 60k
decisions). Reported, in seconds and per decision, from the profile's cumulative times:

* ``updates``: SAC's gradient steps (``SAC.train``);
* ``env_physics``: the compiled cycles of the training env (``CycleBatch.physics``), the
  rest of its decision (``CycleBatch.play`` minus the physics) as ``env_python``;
* ``model_builds``: the exact step matrices of each new context (``physics.model._build``);
* ``settled_starts``: the 2 s passive warm-ups at the resets (``envs.sim._settled_start``);
* ``evaluations``: ``EvalCallback``'s episodes (their physics included), and the total.

The profiler slows Python-heavy parts more than compiled ones: read the split as a ratio.
"""

from __future__ import annotations

import argparse
import cProfile
import json
import os
import pstats
import tempfile
import time
from pathlib import Path

OUT = Path(__file__).with_name("results_training_split.json")

#: (key, file suffix, function name) of each part in the profile
PARTS = (
    ("updates", "stable_baselines3/sac/sac.py", "train"),
    ("env_play", "damper_env/envs/cycle_batch.py", "play"),
    ("env_physics", "damper_env/envs/cycle_batch.py", "physics"),
    ("model_builds", "damper_env/physics/model.py", "_build"),
    ("settled_starts", "damper_env/envs/sim.py", "_settled_start"),
    ("evaluations", "stable_baselines3/common/callbacks.py", "_on_step"),
)


def cumulative(stats: pstats.Stats, suffix: str, name: str) -> float:
    """The largest cumulative time of a function ``name`` in a file ending with ``suffix``."""
    best = 0.0
    for (file, _, func), (_, _, _, ct, _) in stats.stats.items():
        if func == name and file.replace(os.sep, "/").endswith(suffix):
            best = max(best, ct)
    return best


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--decisions", type=int, default=4000)
    ap.add_argument("--n-envs", type=int, default=None, help="training envs (default: the YAML's)")
    ap.add_argument("--out", default=str(OUT))
    args = ap.parse_args(argv)
    from agents.training.run import TrainingRun

    load0 = os.getloadavg()[0]
    with tempfile.TemporaryDirectory() as tmp:
        run = TrainingRun("sac", 0, total_timesteps=args.decisions, n_envs=args.n_envs, log_dir=Path(tmp),
                          eval_freq=args.decisions // 2, progress=False)
        prof = cProfile.Profile()
        t0 = time.perf_counter()
        prof.enable()
        run.setup().learn()
        prof.disable()
        wall = time.perf_counter() - t0
    stats = pstats.Stats(prof)
    parts = {k: cumulative(stats, f, n) for k, f, n in PARTS}
    parts["env_python"] = parts.pop("env_play") - parts["env_physics"]
    parts["total"] = wall
    res = {
        "command": "python benchmarks/training_split.py" + (f" --decisions {args.decisions}" if args.decisions != 4000 else "")
                   + (f" --n-envs {args.n_envs}" if args.n_envs else ""),
        "decisions": args.decisions, "n_envs": run.n_envs, "hyperparams": {k: run.hp.get(k) for k in
                                                                              ("learning_starts", "train_freq", "gradient_steps", "batch_size")},
        "seconds": parts,
        "ms_per_decision": {k: 1e3 * v / args.decisions for k, v in parts.items()},
        "share_of_total": {k: v / wall for k, v in parts.items() if k != "total"},
        "load_average_before_after": [load0, os.getloadavg()[0]],
        "note": "profiled (cProfile): Python-heavy parts are slowed more than compiled ones",
    }
    for k, v in parts.items():
        print(f"{k:15s} {v:7.1f} s  {1e3 * v / args.decisions:6.2f} ms/decision  {v / wall:6.1%}")
    Path(args.out).write_text(json.dumps(res, indent=1))
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
