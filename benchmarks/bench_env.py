"""Benchmark of the Gymnasium layer: single-env step cost and vector-env throughput.

Run:  python benchmarks/bench_env.py   (writes benchmarks/results_env.json; --out PATH writes elsewhere)

Measured (all in one run, the compared variants interleaved repeat by repeat so that
machine load affects both alike; medians over the repeats):
* single env: wall time per ``step`` of ``gymnasium.make("damper_env/SemiActiveDamper-v0")``
  (default kwargs and wrappers, random actions drawn before the timed loop, after one
  reset) vs ``gymnasium.make("Pendulum-v1")``; 7 repeats of 2000 steps. In turn with them,
  the physics of the step alone (the compiled advance-and-measure call the env binds once,
  under the same actions' commands), so the rest of the step is the env's Python. Both envs are
  stepped past their time limit without a reset (``TimeLimit`` only keeps flagging
  ``truncated``), so no reset enters the timing.
* vector env: env steps per second of the native ``DamperVectorEnv`` (one batched physics
  call, ``max_episode_steps=None``) vs ``gymnasium.vector.SyncVectorEnv`` of the same number
  of ``gymnasium.make`` single envs (``max_episode_steps`` = 10**9), at 16 and 64 envs;
  7 repeats, no resets in the timed loop.
Two action sequences: ``random`` (uniform in [-1, 1] every step: a load jump of up to
23 kN each millisecond, the worst case for the stick-slip solver, and what exploration
starts with) and ``smooth`` (a 23.5 Hz sinusoidal load modulation like the tuned
synchronous law and the trained agents).
"""

from __future__ import annotations

import json
import os
import pathlib
import platform
import statistics
import time

import gymnasium as gym
import numpy as np

import damper_env
from damper_env import ENV_ID
from damper_env.envs import DamperVectorEnv

OUT = pathlib.Path(__file__).with_name("results_env.json")
REPEATS = 7
SINGLE_STEPS = 2000
VEC_SIZES = (16, 64)
VEC_ENV_STEPS = 32000  # env steps per repeat (vector steps = VEC_ENV_STEPS / num_envs)
NO_LIMIT = 10**9


def time_single(env, actions) -> float:
    """Wall seconds per step over ``actions``."""
    step = env.step
    t0 = time.perf_counter()
    for a in actions:
        step(a)
    return (time.perf_counter() - t0) / len(actions)


def time_vector(env, actions) -> float:
    """Env steps per second over ``actions`` (n_steps, num_envs, 1)."""
    step = env.step
    t0 = time.perf_counter()
    for a in actions:
        step(a)
    dt = time.perf_counter() - t0
    return actions.shape[0] * actions.shape[1] / dt


def interleaved(*runs, repeats=REPEATS):
    """Run the timings ``runs`` ``repeats`` times, in turn, the first one first in even repeats
    and last in odd ones; a list of results per run."""
    out = [[] for _ in runs]
    for r in range(repeats):
        order = range(len(runs)) if r % 2 == 0 else reversed(range(len(runs)))
        for i in order:
            out[i].append(runs[i]())
    return out


def _actions(kind, rng, n_steps, n_envs=None):
    """(n_steps, [n_envs,] 1) float32 actions of the given kind."""
    shape = (n_steps, 1) if n_envs is None else (n_steps, n_envs, 1)
    if kind == "random":
        return rng.uniform(-1, 1, shape).astype(np.float32)
    t = np.arange(n_steps) * 1e-3
    ph = rng.uniform(0, 2 * np.pi, 1 if n_envs is None else n_envs)
    a = 0.3 * np.cos(2 * np.pi * 23.5 * t[:, None] + ph[None, :])
    return a.reshape(shape).astype(np.float32)


def bench_single(rng, kind="random"):
    ours = gym.make(ENV_ID)
    pend = gym.make("Pendulum-v1")
    ours.reset(seed=0)
    pend.reset(seed=0)
    pend.action_space.seed(0)
    a_ours = list(_actions(kind, rng, SINGLE_STEPS))
    a_pend = [pend.action_space.sample() for _ in range(SINGLE_STEPS)]
    time_single(ours, a_ours[:200])  # warm up (JIT, caches)
    time_single(pend, a_pend[:200])
    # the physics of a step alone: the compiled call the env binds once (``DamperSim._bound_call``,
    # advance and measure), under the same actions' commands, written into the array it reads
    sim = ours.unwrapped.sim
    commands = [float(sim.command_from_action(min(1.0, max(-1.0, float(a[0]))))) for a in a_ours]
    t_ours, t_pend, t_phys = interleaved(lambda: time_single(ours, a_ours), lambda: time_single(pend, a_pend),
                                         lambda: time_physics(sim._call, sim.command, commands))
    ours.close()
    pend.close()
    mo, mp, mph = statistics.median(t_ours), statistics.median(t_pend), statistics.median(t_phys)
    return {
        "actions": kind,
        "steps_per_repeat": SINGLE_STEPS,
        "repeats": REPEATS,
        "damper_us_per_step": mo * 1e6,
        "pendulum_us_per_step": mp * 1e6,
        "ratio_damper_over_pendulum": mo / mp,
        "physics_us_per_step": mph * 1e6,
        "physics_share": mph / mo,
        "damper_us_all": [t * 1e6 for t in t_ours],
        "pendulum_us_all": [t * 1e6 for t in t_pend],
        "physics_us_all": [t * 1e6 for t in t_phys],
    }


def time_physics(call, command: np.ndarray, commands: list) -> float:
    """Wall seconds per step of the bound physics ``call()`` under ``commands`` (N, one per step)."""
    t0 = time.perf_counter()
    for c in commands:
        command[0] = c
        call()
    return (time.perf_counter() - t0) / len(commands)


def bench_vector(n, rng, kind="random"):
    native = DamperVectorEnv(num_envs=n, max_episode_steps=None)
    sync = gym.vector.SyncVectorEnv([lambda: gym.make(ENV_ID, max_episode_steps=NO_LIMIT)] * n)
    native.reset(seed=0)
    sync.reset(seed=0)
    n_steps = VEC_ENV_STEPS // n
    actions = _actions(kind, rng, n_steps, n)
    time_vector(native, actions[:20])
    time_vector(sync, actions[:20])
    r_nat, r_sync = interleaved(lambda: time_vector(native, actions), lambda: time_vector(sync, actions))
    native.close()
    sync.close()
    mn, ms = statistics.median(r_nat), statistics.median(r_sync)
    return {
        "actions": kind,
        "num_envs": n,
        "vector_steps_per_repeat": n_steps,
        "repeats": REPEATS,
        "native_env_steps_per_s": mn,
        "sync_env_steps_per_s": ms,
        "ratio_native_over_sync": mn / ms,
        "native_all": r_nat,
        "sync_all": r_sync,
    }


def main(argv=None):
    import argparse

    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default=str(OUT),
                    help="where to write the JSON (default: %(default)s, the tracked file the README quotes)")
    out = pathlib.Path(ap.parse_args(argv).out)
    rng = np.random.default_rng(0)
    load0 = os.getloadavg()
    singles = [bench_single(rng, k) for k in ("smooth", "random")]
    vec = [bench_vector(n, rng, k) for k in ("smooth", "random") for n in VEC_SIZES]
    load1 = os.getloadavg()

    print(f"single-env step cost (gymnasium.make, median of {REPEATS} x {SINGLE_STEPS} steps)")
    print(f"  {'actions':<8}{'damper us/step':>16}{'Pendulum us/step':>18}{'ratio':>8}{'physics us':>12}{'share':>7}")
    for single in singles:
        print(f"  {single['actions']:<8}{single['damper_us_per_step']:>16.1f}{single['pendulum_us_per_step']:>18.1f}"
              f"{single['ratio_damper_over_pendulum']:>8.2f}{single['physics_us_per_step']:>12.1f}"
              f"{single['physics_share']:>7.2f}")
    print()
    print(f"vector throughput (env steps/s, median of {REPEATS} x {VEC_ENV_STEPS} env steps)")
    print(f"  {'actions':<8}{'num_envs':>8}{'native':>14}{'SyncVectorEnv':>16}{'native/sync':>13}")
    for v in vec:
        print(f"  {v['actions']:<8}{v['num_envs']:>8}{v['native_env_steps_per_s']:>14,.0f}{v['sync_env_steps_per_s']:>16,.0f}"
              f"{v['ratio_native_over_sync']:>13.1f}")
    print()
    print(f"load average before/after: {load0[0]:.2f} / {load1[0]:.2f} on {os.cpu_count()} CPUs")

    res = {
        "env_id": ENV_ID,
        "damper_env_version": damper_env.__version__,
        "gymnasium_version": gym.__version__,
        "numpy_version": np.__version__,
        "python": platform.python_version(),
        "machine": platform.machine(),
        "cpu_count": os.cpu_count(),
        "load_average_before_after": [load0[0], load1[0]],
        "timestamp": time.strftime("%Y-%m-%dT%H:%M:%S"),
        "single_env": singles,
        "vector_env": vec,
    }
    out.write_text(json.dumps(res, indent=2))
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
