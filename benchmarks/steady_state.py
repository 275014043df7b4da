"""How long does the response take to become steady? (justifies the episode length)

    python benchmarks/steady_state.py [--out PATH]   (default: benchmarks/results_steady_state.json)

At the passive optimum's resonance (23.5 Hz) it prints, cycle by cycle, the tip
amplitude (larger blade, half the peak-to-peak of the absolute tip displacement per
excitation cycle):
  * from rest, under the passive load (0.2 kg);
  * from the settled start the env uses (2 s warm-up), under the same load;
  * from the settled start after a step of the load to 0.35 kg and to 0.1 kg equivalents
    (a controller that changes the load must wait this long for its new steady state).
and the time after which every cycle stays within 1 % of the final amplitude.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from agents.evaluation import centrifugal_load_per_kg
from damper_env.envs.vector import DamperVectorEnv

F = 23.5
#: centrifugal load per kg of the default scenario, N/kg
OMEGA_R = centrifugal_load_per_kg()


def cycle_amplitudes(start: str, load_kg: float | None, seconds: float):
    venv = DamperVectorEnv(1, max_episode_steps=None, start=start)
    venv.reset(seed=0, options={"excitation_frequency": F})
    a = 0.0 if load_kg is None else venv.sim.action_for_total_load(load_kg * OMEGA_R)
    if load_kg is None:
        a = venv.sim.action_for_total_load(venv.sim.f_c)
    n = int(round(seconds / venv.cfg.control_period))
    tips = np.empty((n, 2))
    for k in range(n):
        _, _, _, _, info = venv.step(np.full((1, 1), a))
        tips[k] = info["tip_displacement"][0]  # absolute
    per = int(round(1.0 / F / venv.cfg.control_period))
    m = n // per
    c = tips[: m * per].reshape(m, per, 2)
    amp = (0.5 * (c.max(1) - c.min(1))).max(1)
    final = amp[-5:].mean()
    dev = np.abs(amp / final - 1.0)
    bad = np.flatnonzero(dev > 0.01)
    settle = 0.0 if bad.size == 0 else (bad[-1] + 1) * per * venv.cfg.control_period
    return amp, final, settle


def main(argv=None):
    import argparse

    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default=str(Path(__file__).with_name("results_steady_state.json")),
                    help="where to write the JSON (default: %(default)s)")
    path = Path(ap.parse_args(argv).out)
    out = {}
    for label, start, load, secs in [
        ("rest, passive 0.2 kg", "rest", None, 4.0),
        ("settled, passive 0.2 kg", "settled", None, 2.0),
        ("settled, step to 0.35 kg", "settled", 0.35, 3.0),
        ("settled, step to 0.10 kg", "settled", 0.10, 3.0),
    ]:
        amp, final, settle = cycle_amplitudes(start, load, secs)
        out[label] = {"final_amplitude_mm": final * 1e3, "within_1pct_after_s": settle,
                      "first_cycles_mm": (amp[:5] * 1e3).round(3).tolist()}
        print(f"{label:28s} final {final * 1e3:.3f} mm, every cycle within 1 % after {settle:.2f} s; "
              f"first cycles {np.round(amp[:4] * 1e3, 3)} mm")
    path.write_text(json.dumps(out, indent=1))
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
