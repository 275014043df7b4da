"""Where the time of the default training run goes: updates, env physics, context model builds,
settled starts and evaluations, from a profiled short run of the default configuration.

    python benchmarks/training_split.py [--decisions 4000] [--n-envs 1] [--out benchmarks/results_training_split.json]

``python train.py --algo sac``'s configuration (``agents/hyperparams/sac.yml``: the per-cycle
env across the envelope, SAC, one torch thread), trained for ``--decisions`` decisions under
timers in this process (its own log folder in a temporary directory), with one
evaluation every half of the run (the default run evaluates every 3000 of its 60k
decisions). Each part below is wrapped in a wall-clock timer (a profiler would slow the
Python-heavy learner far more than the compiled physics); reported, in seconds and per
decision:

* ``updates``: SAC's gradient steps (``SAC.train``);
* ``env_physics``: the compiled cycles of the training env (``CycleBatch.physics``), the
  rest of its decision (``CycleBatch.play`` minus the physics) as ``env_python``;
* ``model_builds``: the exact step matrices of each new context (``physics.model._build_matrices``);
* ``settled_starts``: the 2 s passive warm-ups at the resets (``envs.sim._settled_start``);
* ``evaluations``: ``EvalCallback``'s episodes (their physics included; their model builds
  and settled starts are counted there and in those parts too),
* ``total``: setup and learning, of which the rest is SB3's loop (actions, replay buffer,
  callbacks) and the setup (the run's checks, the passive reference return).
"""

from __future__ import annotations

import argparse
import json
import os
import tempfile
import time
from pathlib import Path

OUT = Path(__file__).with_name("results_training_split.json")

class _Timer:
    """Wraps ``owner.name`` so that every call adds its wall time to ``self.seconds``."""

    def __init__(self, owner, name: str):
        self.seconds, self.calls = 0.0, 0
        self.owner, self.name, self.inner = owner, name, getattr(owner, name)
        timer = self

        def timed(*args, **kwargs):
            t0 = time.perf_counter()
            try:
                return timer.inner(*args, **kwargs)
            finally:
                timer.seconds += time.perf_counter() - t0
                timer.calls += 1

        setattr(owner, name, timed)

    def restore(self):
        setattr(self.owner, self.name, self.inner)


def _timers() -> dict:
    from stable_baselines3 import SAC
    from stable_baselines3.common.callbacks import EvalCallback

    from damper_env.envs import sim
    from damper_env.envs.cycle_batch import CycleBatch
    from damper_env.physics import model

    return {"updates": _Timer(SAC, "train"), "env_play": _Timer(CycleBatch, "play"),
            "env_physics": _Timer(CycleBatch, "physics"), "model_builds": _Timer(model, "_build_matrices"),
            "settled_starts": _Timer(sim, "_settled_start"), "evaluations": _Timer(EvalCallback, "_on_step")}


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
        timers = _timers()
        t0 = time.perf_counter()
        try:
            run.setup().learn()
        finally:
            for t in timers.values():
                t.restore()
        wall = time.perf_counter() - t0
    parts = {k: t.seconds for k, t in timers.items()}
    calls = {k: t.calls for k, t in timers.items()}
    parts["env_python"] = parts.pop("env_play") - parts["env_physics"]
    parts["total"] = wall
    res = {
        "command": "python benchmarks/training_split.py" + (f" --decisions {args.decisions}" if args.decisions != 4000 else "")
                   + (f" --n-envs {args.n_envs}" if args.n_envs else ""),
        "decisions": args.decisions, "n_envs": run.n_envs, "hyperparams": {k: run.hp.get(k) for k in
                                                                              ("learning_starts", "train_freq", "gradient_steps", "batch_size")},
        "seconds": parts,
        "calls": calls,
        "ms_per_decision": {k: 1e3 * v / args.decisions for k, v in parts.items()},
        "share_of_total": {k: v / wall for k, v in parts.items() if k != "total"},
        "load_average_before_after": [load0, os.getloadavg()[0]],
    }
    for k, v in parts.items():
        print(f"{k:15s} {v:7.1f} s  {1e3 * v / args.decisions:6.2f} ms/decision  {v / wall:6.1%}")
    Path(args.out).write_text(json.dumps(res, indent=1))
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
