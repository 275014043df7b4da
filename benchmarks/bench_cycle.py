"""Cost of one decision of the per-cycle env (the env alone, no policy).

Run:  python benchmarks/bench_cycle.py   (writes benchmarks/results_cycle.json; --out PATH writes elsewhere)

``gymnasium.make("damper_env/SemiActiveDamperCycle-v0", excitation_frequency=23.5)`` with
its default kwargs and wrappers, reset once (the 2 s settled warm-up is not timed), then
stepped with a constant schedule (``passive_action()``: the passive load, zero harmonics)
for 48 decisions (one episode; the time limit only flags ``truncated``) per repeat, 7
repeats, alternating with the same env stepped through the step-by-step reference loop
(``play_schedule_reference``, the path before the compiled one). Reported: the median over
the repeats of the wall time per decision of each and their ratio, the 1 ms
steps a decision runs at 23.5 Hz, and the load average before and after (the machine is
shared, so quote the figure with its load).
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
    args = ap.parse_args(argv)
    load0 = os.getloadavg()
    import damper_env.envs.per_cycle as per_cycle
    from damper_env.envs.cycle import play_schedule, play_schedule_reference

    def timed(play):
        per_cycle.play_schedule = play
        try:
            env = gym.make(ENV_ID, excitation_frequency=FREQUENCY_HZ)
            env.reset(seed=0)
            action = env.unwrapped.passive_action().astype(np.float32)
            env.step(action)  # compile and warm caches outside the timing
            n = 0
            for _ in range(DECISIONS):
                n += env.step(action)[4]["cycle_steps"]
            return env, action, n / DECISIONS
        finally:
            per_cycle.play_schedule = play_schedule

    # the compiled loop and the step-by-step reference, repeat by repeat in turn
    runs = {"compiled": timed(play_schedule), "reference": timed(play_schedule_reference)}
    per_decision, steps, per_reference = [], [], []
    for _ in range(args.repeats):
        for key, out in (("compiled", per_decision), ("reference", per_reference)):
            env, action, n_steps = runs[key]
            per_cycle.play_schedule = play_schedule if key == "compiled" else play_schedule_reference
            t0 = time.perf_counter()
            for _ in range(DECISIONS):
                env.step(action)
            out.append((time.perf_counter() - t0) / DECISIONS)
            if key == "compiled":
                steps.append(n_steps)
        per_cycle.play_schedule = play_schedule
    load1 = os.getloadavg()
    med = statistics.median(per_decision)
    med_ref = statistics.median(per_reference)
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
        "load_average_before_after": [load0[0], load1[0]],
        "cpu_count": os.cpu_count(),
        "damper_env_version": damper_env.__version__,
        "python": platform.python_version(),
        "timestamp": time.strftime("%Y-%m-%dT%H:%M:%S"),
    }
    print(f"{ENV_ID} at {FREQUENCY_HZ} Hz, constant schedule: {res['ms_per_decision_median']:.2f} ms per decision "
          f"(median of {args.repeats} x {DECISIONS}; all: {', '.join(f'{t:.2f}' for t in res['ms_per_decision_all'])}), "
          f"{res['control_steps_per_decision']:.2f} control steps of 1 ms each; step-by-step reference "
          f"{res['reference_ms_per_decision_median']:.2f} ms ({res['reference_over_compiled']:.2f}x); load average {load0[0]:.2f} / "
          f"{load1[0]:.2f} on {os.cpu_count()} CPUs")
    pathlib.Path(args.out).write_text(json.dumps(res, indent=1))
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
