"""Convergence of the HBM solution in the number of harmonics H and of AFT samples N.

Cases: the passive dampers of 0.1, 0.2 and 0.5 kg at their band peaks and the 0.2 kg one
off it (25 Hz), the tuned synchronous law at its band peak (23.3 Hz), and a deep
modulation under which both faces open for 7-12 % of the period. For each, the larger
tip amplitude and the total friction energy per cycle against a reference at H = 41,
N = 4096. Writes ``benchmarks/results_hbm_convergence.json``.

    python benchmarks/hbm_convergence.py
"""

from __future__ import annotations

import json
import math
import pathlib
import time

import numpy as np

from damper_env.hbm import steady_state

A, PHI, N0 = 7895.683520871488, 0.5235987755982988, 15791.367041742977  # agents/tuned_laws.json
TUNED = {"mean": N0, "cos": [A * math.cos(PHI)], "sin": [-A * math.sin(PHI)]}
OPENING = {"mean": 4000.0, "cos": [3000.0], "sin": [3000.0]}
CASES = {
    "passive 0.1 kg, 23.4 Hz (peak)": dict(frequency=23.4, damper_mass=0.1),
    "passive 0.2 kg, 23.6 Hz (peak)": dict(frequency=23.6, damper_mass=0.2),
    "passive 0.5 kg, 23.8 Hz (peak)": dict(frequency=23.8, damper_mass=0.5),
    "passive 0.2 kg, 25.0 Hz": dict(frequency=25.0, damper_mass=0.2),
    "tuned synchronous law, 23.3 Hz (peak)": dict(frequency=23.3, schedule=TUNED),
    "faces open (4 kN + 3 kN cos + 3 kN sin), 23.5 Hz": dict(frequency=23.5, schedule=OPENING),
}
HARMONICS = (1, 3, 5, 7, 9, 11, 15, 21, 31)
SAMPLES = (32, 64, 128, 256, 512, 1024, 4096)
REFERENCE = (41, 4096)


def _metrics(sol):
    return {"tip_mm": float(sol.max_tip_amplitude * 1e3),
            "friction_mJ": float(sol.friction_energy_per_cycle.sum() * 1e3),
            "converged": bool(sol.converged),
            "open_fraction": float((sol.contact["status"] == 0).mean())}


def _errors(m, ref):
    fr = ref["friction_mJ"]
    m.update(tip_error_pct=100 * (m["tip_mm"] / ref["tip_mm"] - 1),
             friction_error_pct=100 * (m["friction_mJ"] / fr - 1) if fr > 1e-6 else 0.0,
             friction_error_mJ=m["friction_mJ"] - fr)
    return m


def main(out_path=None):
    out = {"reference": {"harmonics": REFERENCE[0], "samples": REFERENCE[1]}, "cases": {}}
    t0 = time.perf_counter()
    for name, kw in CASES.items():
        kw = dict(kw)
        f = kw.pop("frequency")
        ref = _metrics(steady_state(f, harmonics=REFERENCE[0], samples=REFERENCE[1], **kw))
        rows_h = []
        for h in HARMONICS:
            n = max(256, 1 << math.ceil(math.log2(16 * (2 * h + 1))))
            m = _metrics(steady_state(f, harmonics=h, samples=n, **kw))
            m.update(harmonics=h, samples=n)
            rows_h.append(_errors(m, ref))
        rows_n = []
        for n in SAMPLES:
            m = _metrics(steady_state(f, harmonics=7, samples=n, **kw))
            m.update(harmonics=7, samples=n)
            rows_n.append(_errors(m, ref))
        out["cases"][name] = {"reference": ref, "harmonics": rows_h, "samples_at_H7": rows_n}
        print(f"{name}: reference tip {ref['tip_mm']:.4f} mm, friction {ref['friction_mJ']:.2f} mJ, "
              f"open {100 * ref['open_fraction']:.1f} %")
        for m in rows_h:
            print(f"   H={m['harmonics']:2d} N={m['samples']:4d}  tip {m['tip_error_pct']:+7.3f} %  "
                  f"friction {m['friction_error_pct']:+7.3f} % ({m['friction_error_mJ']:+.3f} mJ)")
        for m in rows_n:
            print(f"   H= 7 N={m['samples']:4d}  tip {m['tip_error_pct']:+7.3f} %  "
                  f"friction {m['friction_error_pct']:+7.3f} % ({m['friction_error_mJ']:+.3f} mJ)")
    out["wall_time_s"] = round(time.perf_counter() - t0, 1)
    path = pathlib.Path(out_path) if out_path else pathlib.Path(__file__).with_name("results_hbm_convergence.json")
    path.write_text(json.dumps(out, indent=1))
    print(f"wrote {path} in {out['wall_time_s']} s")
    return out


if __name__ == "__main__":
    np.set_printoptions(precision=4)
    import argparse

    ap = argparse.ArgumentParser(description=(__doc__ or "").strip().splitlines()[0])
    ap.add_argument("--out", default=None, help="where to write the results (default: benchmarks/results_hbm_convergence.json)")
    main(ap.parse_args().out)
