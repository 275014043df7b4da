"""Does ``actuation="dissipative"`` converge as the core's substep shrinks?

    python benchmarks/dissipative_convergence.py [--out PATH]
        (default: benchmarks/results_dissipative_convergence.json)

The tuned synchronous law (``agents/tuned_laws.json``) at the passive optimum's band peak
(23.5 Hz), from the settled start, 3 s, the last 1 s measured; the control period stays
1 ms and the core's substep is halved from 0.5 ms to 1/32 ms. Printed per substep, for the
dissipative mode and the force actuator (``"semi-active"``) as a control: the tip amplitude
(larger blade, half the peak-to-peak of the absolute tip displacement), the friction
dissipation and the actuator's work per cycle, and the summed positive increments of the
actuator's work per 1 ms step.

The dissipative mode's clipped load runs through the 0.3 ms actuator lag piece by piece,
so its dynamics change with the substep until a piece is well below the lag; the env's
``DISSIPATIVE_SUBSTEP`` is chosen from this table.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

import damper_env.envs.config as config  # make_config reads the substeps there
from agents.controllers import SynchronousModulation
from agents.tuning import load_tuned
from damper_env.envs.semi_active import SemiActiveDamperEnv
from damper_env.physics import energy_ledger

F = 23.5  # Hz
T_RUN = 3.0  # s
WINDOW = 1.0  # s
SUBSTEPS_MS = (0.5, 0.25, 0.125, 0.0625, 0.03125)


def run(actuation: str, substep: float) -> dict:
    """One run with the core's substep forced to ``substep`` s (1 ms control period)."""
    saved = config.SUBSTEP, config.DISSIPATIVE_SUBSTEP
    config.SUBSTEP = config.DISSIPATIVE_SUBSTEP = substep
    try:
        env = SemiActiveDamperEnv(actuation=actuation, excitation_frequency=F)
    finally:
        config.SUBSTEP, config.DISSIPATIVE_SUBSTEP = saved
    assert abs(env.sim.model.substep - substep) < 1e-15
    t0 = time.perf_counter()
    obs, info = env.reset(seed=3)
    ctrl = SynchronousModulation(**load_tuned()["synchronous_modulation"])
    ctrl.bind(env.sim)
    ctrl.reset(1)
    dt = env.cfg.control_period
    n, n_win = int(round(T_RUN / dt)), int(round(WINDOW / dt))
    tips = np.empty((n_win, 2))
    w_prev, pos = info["actuator_work"], 0.0
    for k in range(n):
        if k == n - n_win:
            e0 = energy_ledger(env.sim.model, env.sim.states)
            w0 = info["actuator_work"]
        obs, _, _, _, info = env.step(np.array([ctrl(obs[None])[0]], np.float32))
        pos += max(info["actuator_work"] - w_prev, 0.0)
        w_prev = info["actuator_work"]
        if k >= n - n_win:
            tips[k - (n - n_win)] = info["tip_displacement"]
    e1 = energy_ledger(env.sim.model, env.sim.states)
    cycles = WINDOW * F
    return {
        "actuation": actuation,
        "substep_ms": substep * 1e3,
        "tip_amplitude_mm": float((0.5 * np.ptp(tips, axis=0)).max() * 1e3),
        "friction_mj_per_cycle": float((e1["friction"].sum() - e0["friction"].sum()) / cycles * 1e3),
        "actuator_work_mj_per_cycle": float((info["actuator_work"] - w0) / cycles * 1e3),
        "positive_actuator_increments_j": float(pos),
        "wall_s": round(time.perf_counter() - t0, 2),
    }


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default=str(Path(__file__).with_name("results_dissipative_convergence.json")))
    args = ap.parse_args(argv)
    rows = []
    print("| actuation | substep (ms) | tip (mm) | friction (mJ/cycle) | actuator work (mJ/cycle) | positive increments (J) |")
    print("|---|---|---|---|---|---|")
    for actuation in ("dissipative", "semi-active"):
        for h in SUBSTEPS_MS:
            r = run(actuation, h * 1e-3)
            rows.append(r)
            print(f"| {actuation} | {h:g} | {r['tip_amplitude_mm']:.3f} | {r['friction_mj_per_cycle']:.1f} | "
                  f"{r['actuator_work_mj_per_cycle']:+.1f} | {r['positive_actuator_increments_j']:.2e} |", flush=True)
    out = {"frequency_hz": F, "run_s": T_RUN, "window_s": WINDOW, "control_period_s": 1e-3,
           "env_dissipative_substep_ms": config.DISSIPATIVE_SUBSTEP * 1e3, "rows": rows}
    Path(args.out).write_text(json.dumps(out, indent=1))
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
