"""The brake (``actuation="brake"``): convergence in the core's substep, build time and cost.

    python benchmarks/brake_convergence.py [--out PATH]
        (default: benchmarks/results_brake_convergence.json)

Convergence: at the passive optimum's band peak (23.5 Hz, 0.2 kg), from 2 s of released
(passive) warm-up, 3 s under a clamp command held per 1 ms control period, the last 1 s
measured; the substep is halved from 0.5 ms (the env's) to 1/16 ms. Three commands: a
constant clamp of 0.3 F_b,max, an on-off clamp at twice the excitation frequency (F_b,max
for half of each half-cycle) and random clamps (uniform, a new one every 1 ms, one seed).
Printed per substep: the larger tip's amplitude (half its peak-to-peak), the brake's and
the faces' dissipation per cycle, and the ledger's residual over the run relative to what
was dissipated.

Cost: the build of the brake's 48 combinations against the force actuator's 16 (median of
3, cache cleared), and 1 s of response at 23.5 Hz under the constant clamp against the same
second of ``"semi-active"`` physics under a constant load (median of 5), both one core.
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
from pathlib import Path

import numpy as np

from damper_env.physics import (
    BrakeParams,
    ScenarioParams,
    advance,
    energy_ledger,
    excitation_array,
    initial_state,
)
from damper_env.physics import model as model_mod
from damper_env.physics.state import stored_energy

F = 23.5  # Hz
WARM, T_RUN, WINDOW = 2.0, 3.0, 1.0  # s
SUBSTEPS_MS = (0.5, 0.25, 0.125, 0.0625)
OUT = Path(__file__).with_name("results_brake_convergence.json")


def commands(kind: str, n: int, fmax: float) -> np.ndarray:
    """One clamp command (N) per 1 ms control period."""
    t = 1e-3 * np.arange(n)
    if kind == "constant":
        return np.full(n, 0.3 * fmax)
    if kind == "onoff_2x":
        return np.where(np.sin(2 * np.pi * 2 * F * t) > 0.0, fmax, 0.0)
    return np.random.default_rng(0).uniform(0.0, fmax, n)


def run(kind: str, substep: float) -> dict:
    sc = ScenarioParams(brake=BrakeParams())
    model = model_mod.build_model(sc, substep)
    exc = excitation_array(F, sc.excitation.amplitude, 0.0, sc.excitation.interblade_phase, 1)
    st = initial_state(model)
    per = int(round(1e-3 / substep))
    advance(model, st, 0.0, exc, int(round(WARM / substep)))
    lay = model.layout
    st[0, lay.w_ext : lay.d_fric + 2] = 0.0
    st[0, lay.w_act] = 0.0
    st[0, lay.stored_ref] = stored_energy(model, st)[0]
    n_ctl = int(round(T_RUN / 1e-3))
    cmds = commands(kind, n_ctl, sc.brake.max_clamp)
    tips = []
    e0 = None
    for i, c in enumerate(cmds):
        if i == int(round((T_RUN - WINDOW) / 1e-3)):
            e0 = energy_ledger(model, st)
        _, hist = advance(model, st, c, exc, per, history=True)
        if i >= int(round((T_RUN - WINDOW) / 1e-3)):
            tips.append(hist[0, :, :2])
    e1 = energy_ledger(model, st)
    tip = np.concatenate(tips)
    cycles = WINDOW * F
    dissipated = e1["material"][0] + e1["friction"].sum() + e1["brake"][0]
    res = e1["input"][0] - e1["material"][0] - e1["friction"].sum() - e1["stored"][0]
    return {
        "substep_ms": 1e3 * substep,
        "tip_amplitude_mm": 1e3 * float(0.5 * np.ptp(tip, axis=0).max()),
        "brake_mj_per_cycle": 1e3 * float(e1["brake"][0] - e0["brake"][0]) / cycles,
        "faces_mj_per_cycle": 1e3 * float((e1["friction"] - e0["friction"]).sum()) / cycles,
        "ledger_residual_relative": float(res / dissipated),
        "unsettled_per_substep": float(st[0, lay.unsettled] / ((WARM + T_RUN) / substep)),
    }


def costs() -> dict:
    out = {}
    for name, sc in (("force", ScenarioParams()), ("brake", ScenarioParams(brake=BrakeParams()))):
        times = []
        for _ in range(3):
            model_mod._build.cache_clear()
            t = time.perf_counter()
            model = model_mod.build_model(sc)
            times.append(time.perf_counter() - t)
        exc = excitation_array(F, sc.excitation.amplitude, 0.0, sc.excitation.interblade_phase, 1)
        st0 = initial_state(model)
        cmd = 0.3 * sc.brake.max_clamp if sc.brake is not None else 1000.0
        sim = []
        for _ in range(5):
            st = st0.copy()
            t = time.perf_counter()
            advance(model, st, cmd, exc, int(round(1.0 / model.substep)))
            sim.append(time.perf_counter() - t)
        out[name] = {"build_s": statistics.median(times), "per_simulated_s": statistics.median(sim[1:])}
    out["build_ratio"] = out["brake"]["build_s"] / out["force"]["build_s"]
    out["cost_ratio"] = out["brake"]["per_simulated_s"] / out["force"]["per_simulated_s"]
    return out


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default=str(OUT))
    args = ap.parse_args(argv)
    result = {"frequency_hz": F, "convergence": {}, "cost": costs()}
    c = result["cost"]
    print(f"build: brake {c['brake']['build_s']:.2f} s, force actuator {c['force']['build_s']:.2f} s "
          f"({c['build_ratio']:.1f}x); 1 s of response: {1e3 * c['brake']['per_simulated_s']:.1f} ms against "
          f"{1e3 * c['force']['per_simulated_s']:.1f} ms ({c['cost_ratio']:.2f}x)")
    for kind in ("constant", "onoff_2x", "random"):
        rows = [run(kind, 1e-3 * h) for h in SUBSTEPS_MS]
        result["convergence"][kind] = rows
        for r in rows:
            print(f"{kind:9s} {r['substep_ms']:.4f} ms: tip {r['tip_amplitude_mm']:.4f} mm, brake "
                  f"{r['brake_mj_per_cycle']:.2f} mJ/cycle, faces {r['faces_mj_per_cycle']:.2f} mJ/cycle, ledger "
                  f"{r['ledger_residual_relative']:.1e}, unsettled {r['unsettled_per_substep']:.4f}")
    Path(args.out).write_text(json.dumps(result, indent=1) + "\n")


if __name__ == "__main__":
    main()
