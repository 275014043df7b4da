"""Training throughput with contexts drawn at every reset against the nominal env.

    python benchmarks/contexts_throughput.py [--pairs 5] [--out benchmarks/results_contexts_throughput.json]

A new friction coefficient or contact stiffness changes the step matrices, so each reset
with ``contexts="envelope"`` builds a model (cached by value; a fresh draw always misses).
Two measures, each in pairs (nominal, then envelope, back to back; ratios per pair, medians),
on the per-cycle env with the default run's env arguments:

* ``sac``: decisions per second of SAC learning (the default hyperparameters of
  ``agents/hyperparams/sac.yml``, 1 torch thread), 1500 decisions after 500 random ones;
  what training sees;
* ``env``: decisions per second of the env alone under random actions (resets included):
  the worst case, with no learner to hide the builds.

Prints one line per measure and writes the JSON.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from pathlib import Path

import gymnasium as gym
import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import damper_env  # noqa: E402

BASE = {"resonance_fraction": 0.5, "stress_weight": 1.0}
VARIANTS = {"nominal": {}, "envelope": {"contexts": "envelope", "reward_normalization": "excitation"}}


def env_rate(kw: dict, episodes: int, seed: int) -> float:
    env = gym.make(damper_env.CYCLE_ENV_ID, **BASE, **kw)
    rng = np.random.default_rng(seed)
    n, t0 = 0, time.perf_counter()
    for ep in range(episodes):
        env.reset(seed=seed + ep)
        done = False
        while not done:
            _, _, te, tr, _ = env.step(rng.uniform(-1, 1, env.action_space.shape).astype(np.float32))
            n += 1
            done = te or tr
    return n / (time.perf_counter() - t0)


def sac_rate(kw: dict, steps: int, seed: int) -> float:
    import torch
    from stable_baselines3 import SAC

    torch.set_num_threads(1)
    env = gym.make(damper_env.CYCLE_ENV_ID, **BASE, **kw)
    model = SAC("MlpPolicy", env, learning_rate=1e-3, buffer_size=100_000, batch_size=256, learning_starts=500,
                gamma=0.95, policy_kwargs={"net_arch": [64, 64]}, seed=seed, device="cpu")
    model.learn(500)  # random steps: the buffer fills
    t0 = time.perf_counter()
    model.learn(steps, reset_num_timesteps=False)
    return steps / (time.perf_counter() - t0)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--pairs", type=int, default=5, help="pairs per measure (default: %(default)s)")
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "results_contexts_throughput.json"))
    args = ap.parse_args(argv)
    out = {"command": "python benchmarks/contexts_throughput.py", "pairs": args.pairs}
    for name, fn, arg in (("env", env_rate, 12), ("sac", sac_rate, 1500)):
        rates = {k: [] for k in VARIANTS}
        ratios = []
        for p in range(args.pairs):
            r = {k: fn(kw, arg, 100 * p) for k, kw in VARIANTS.items()}
            for k in VARIANTS:
                rates[k].append(r[k])
            ratios.append(r["envelope"] / r["nominal"])
        out[name] = {"decisions_per_s": {k: [round(x, 1) for x in v] for k, v in rates.items()},
                     "median_decisions_per_s": {k: round(statistics.median(v), 1) for k, v in rates.items()},
                     "ratio_envelope_to_nominal": [round(x, 3) for x in ratios],
                     "median_ratio": round(statistics.median(ratios), 3)}
        print(f"{name}: envelope / nominal decisions per second, median of {args.pairs} pairs: "
              f"{out[name]['median_ratio']:.3f} (nominal {out[name]['median_decisions_per_s']['nominal']:.0f}/s)")
    Path(args.out).write_text(json.dumps(out, indent=1) + "\n")


if __name__ == "__main__":
    main()
