"""Cost of one decision of the per-cycle env (the env alone, no policy).

Run:  python benchmarks/bench_cycle.py   (writes benchmarks/results_cycle.json; --out PATH writes elsewhere)

``gymnasium.make("damper_env/SemiActiveDamperCycle-v0", excitation_frequency=23.5)`` with
its default kwargs and wrappers, reset once (the 2 s settled warm-up is not timed), then
stepped with a constant schedule (``passive_action()``: the passive load, zero harmonics)
for 48 decisions (one episode; the time limit only flags ``truncated``) per repeat, 7
repeats, in turn with two others: the same env stepped through the step-by-step reference
(``CycleBatch.play_reference``: ``DamperSim.step`` once per 1 ms and the features in numpy,
the path before issue 20), and the physics a decision contains alone (``CycleBatch.physics``:
the compiled schedule loop of one cycle, and nothing of the env around it). Reported: the
median over the repeats of the wall time per decision of each, their ratios, the 1 ms steps
a decision runs at 23.5 Hz, and the load average before and after (the machine is shared,
so quote the figure with its load).

``--vector`` adds the per-cycle native vector env (``gymnasium.make_vec``, 16 envs) against
Gymnasium's ``SyncVectorEnv`` of 16 single envs, in turn, under the constant schedule and
under random schedules (a new uniform action every decision), all 16 at 23.5 Hz (at mixed
frequencies the cycles differ in length and ``SyncVectorEnv`` cannot batch the histories);
then the native env alone at 16 frequencies across the band. Reported: decisions per second
of each (medians of the repeats, 12 vector steps each) and their ratio.
"""

from __future__ import annotations

import argparse
import json
import os
import pathlib
import platform
import statistics
import time

import gymnasium as gym
import numpy as np

import damper_env

ENV_ID = "damper_env/SemiActiveDamperCycle-v0"
OUT = pathlib.Path(__file__).with_name("results_cycle.json")
FREQUENCY_HZ = 23.5
REPEATS = 7
DECISIONS = 48


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default=str(OUT), help="where to write the JSON (default: %(default)s)")
    ap.add_argument("--repeats", type=int, default=REPEATS, help="repeats of 48 decisions (default: %(default)s)")
    ap.add_argument("--vector", action="store_true", help="also time the native vector env against SyncVectorEnv")
    args = ap.parse_args(argv)
    load0 = os.getloadavg()

    def make(reference: bool):
        env = gym.make(ENV_ID, excitation_frequency=FREQUENCY_HZ)
        env.reset(seed=0)
        batch = env.unwrapped.batch
        if reference:
            batch.play = batch.play_reference  # this env only
        action = env.unwrapped.passive_action().astype(np.float32)
        env.step(action)  # compile and warm caches outside the timing
        return env, action

    row = np.zeros(1, dtype=np.int64)

    def physics(env, action):
        """One decision's physics alone: the compiled cycle, then the clock moved on."""
        b = env.unwrapped.batch
        n = b.physics(action[None].astype(np.float64), row)[0]
        b.k[row] += n
        b.cycle[row] += 1
        return int(n[0])

    runs = {"compiled": make(False), "reference": make(True), "physics": make(False)}
    times = {k: [] for k in runs}
    steps = []
    for _ in range(args.repeats):
        for key, (env, action) in runs.items():
            n = 0
            t0 = time.perf_counter()
            if key == "physics":
                for _ in range(DECISIONS):
                    n += physics(env, action)
            else:
                for _ in range(DECISIONS):
                    env.step(action)
            times[key].append((time.perf_counter() - t0) / DECISIONS)
            if key == "physics":
                steps.append(n / DECISIONS)
    per_decision, per_reference, per_physics = times["compiled"], times["reference"], times["physics"]
    load1 = os.getloadavg()
    med = statistics.median(per_decision)
    med_ref = statistics.median(per_reference)
    med_phys = statistics.median(per_physics)
    res = {
        "env_id": ENV_ID,
        "excitation_frequency_hz": FREQUENCY_HZ,
        "action": "constant schedule: passive_action() (the passive load, zero harmonics)",
        "decisions_per_repeat": DECISIONS,
        "repeats": args.repeats,
        "ms_per_decision_median": med * 1e3,
        "ms_per_decision_all": [t * 1e3 for t in per_decision],
        "control_steps_per_decision": statistics.mean(steps),
        "us_per_control_step_median": med / statistics.mean(steps) * 1e6,
        "reference_ms_per_decision_median": med_ref * 1e3,
        "reference_over_compiled": med_ref / med,
        "physics_ms_per_decision_median": med_phys * 1e3,
        "physics_ms_per_decision_all": [t * 1e3 for t in per_physics],
        "compiled_over_physics": med / med_phys,
        "load_average_before_after": [load0[0], load1[0]],
        "cpu_count": os.cpu_count(),
        "damper_env_version": damper_env.__version__,
        "python": platform.python_version(),
        "timestamp": time.strftime("%Y-%m-%dT%H:%M:%S"),
    }
    print(f"{ENV_ID} at {FREQUENCY_HZ} Hz, constant schedule: {res['ms_per_decision_median']:.2f} ms per decision "
          f"(median of {args.repeats} x {DECISIONS}; all: {', '.join(f'{t:.2f}' for t in res['ms_per_decision_all'])}), "
          f"{res['control_steps_per_decision']:.2f} control steps of 1 ms each; step-by-step reference "
          f"{res['reference_ms_per_decision_median']:.2f} ms ({res['reference_over_compiled']:.2f}x); the physics alone "
          f"{res['physics_ms_per_decision_median']:.3f} ms (the env is {res['compiled_over_physics']:.2f}x it); load average {load0[0]:.2f} / "
          f"{load1[0]:.2f} on {os.cpu_count()} CPUs")
    if args.vector:
        res["vector"] = time_vector(args.repeats)
        for key, v in res["vector"].items():
            print(f"{key}: native {v['native_decisions_per_s']:.0f} decisions/s"
                  + (f", SyncVectorEnv {v['sync_decisions_per_s']:.0f} ({v['native_over_sync']:.2f}x)" if "sync_decisions_per_s" in v else ""))
        res["load_average_after_vector"] = os.getloadavg()[0]
    pathlib.Path(args.out).write_text(json.dumps(res, indent=1))
    print(f"wrote {args.out}")


N_VEC = 16
VEC_STEPS = 12


def time_vector(repeats: int) -> dict:
    """Decisions per second of the native per-cycle vector env and of ``SyncVectorEnv``."""
    out = {}
    rng = np.random.default_rng(0)
    for actions in ("constant", "random"):
        envs = {
            "native": gym.make_vec(ENV_ID, num_envs=N_VEC, excitation_frequency=FREQUENCY_HZ),
            "sync": gym.make_vec(ENV_ID, num_envs=N_VEC, vectorization_mode="sync", excitation_frequency=FREQUENCY_HZ),
        }
        times = {k: [] for k in envs}
        for env in envs.values():
            env.reset(seed=0)
        const = np.tile(envs["native"].unwrapped.batch.passive_action(0), (N_VEC, 1)).astype(np.float32)
        for env in envs.values():
            env.step(const)  # warm caches
        for _ in range(repeats):
            acts = [const if actions == "constant" else rng.uniform(-1, 1, const.shape).astype(np.float32)
                    for _ in range(VEC_STEPS)]
            for key, env in envs.items():
                t0 = time.perf_counter()
                for a in acts:
                    env.step(a)
                times[key].append((time.perf_counter() - t0) / (VEC_STEPS * N_VEC))
        nat, syn = statistics.median(times["native"]), statistics.median(times["sync"])
        out[f"{actions}_16_envs_23.5Hz"] = {"native_decisions_per_s": 1 / nat, "sync_decisions_per_s": 1 / syn,
                                           "native_over_sync": syn / nat,
                                           "native_ms_per_decision_all": [t * 1e3 for t in times["native"]],
                                           "sync_ms_per_decision_all": [t * 1e3 for t in times["sync"]]}
    lo, hi = 22.0, 29.0
    freqs = np.linspace(lo, hi, N_VEC)
    env = gym.make_vec(ENV_ID, num_envs=N_VEC)
    env.unwrapped.reset_many([0] * N_VEC, [{"excitation_frequency": float(f)} for f in freqs])
    const = np.tile(env.unwrapped.batch.passive_action(0), (N_VEC, 1)).astype(np.float32)
    ts = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(VEC_STEPS):
            env.step(const)
        ts.append((time.perf_counter() - t0) / (VEC_STEPS * N_VEC))
    out["constant_16_envs_22-29Hz"] = {"native_decisions_per_s": 1 / statistics.median(ts),
                                       "native_ms_per_decision_all": [t * 1e3 for t in ts]}
    return out


if __name__ == "__main__":
    main()
