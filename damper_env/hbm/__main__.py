"""``python -m damper_env.hbm --sweep``: the passive sweep over 0.1-0.5 kg and the optimum by HBM.

    python -m damper_env.hbm --sweep                 # 9 masses on the evaluation grid
    python -m damper_env.hbm --sweep --refine        # and the continuous optimum mass
    python -m damper_env.hbm --sweep --json out.json
"""

from __future__ import annotations

import argparse
import json
import sys

from .design import PASSIVE_MASSES, passive_sweep


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m damper_env.hbm", description=__doc__.splitlines()[0])
    ap.add_argument("--sweep", action="store_true", help="passive sweep over the masses and the passive optimum")
    ap.add_argument("--masses", type=float, nargs="+", default=list(PASSIVE_MASSES), help="damper masses, kg")
    ap.add_argument("--refine", action="store_true", help="also minimise the band peak over the continuous mass")
    ap.add_argument("--harmonics", type=int, default=None, help="HBM harmonics (default: the solver's)")
    ap.add_argument("--json", default=None, help="write the sweep to this JSON file")
    args = ap.parse_args(argv)
    if not args.sweep:
        ap.print_help()
        return 2
    try:
        res = passive_sweep(args.masses, refine=args.refine, harmonics=args.harmonics)
    except ValueError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    print("passive sweep by HBM (evaluation grid, band peak of the larger blade's tip)")
    print(f"{'mass kg':>8} {'band peak mm':>13} {'at Hz':>6} {'root stress MPa':>16} {'friction mJ/cycle':>18}")
    rows = []
    for d in res.designs:
        s = d.peak_solution
        rows.append({"damper_mass_kg": d.damper_mass, "band_peak_mm": d.band_peak * 1e3,
                     "peak_frequency_hz": d.peak_frequency, "root_stress_at_peak_MPa": s.root_stress_amplitude.max() / 1e6,
                     "friction_at_peak_mJ": s.friction_energy_per_cycle.sum() * 1e3,
                     "converged": all(x.converged for x in d.solutions)})
        r = rows[-1]
        mark = "  <- optimum" if d is res.optimum else ""
        print(f"{r['damper_mass_kg']:8.3f} {r['band_peak_mm']:13.4f} {r['peak_frequency_hz']:6.2f} "
              f"{r['root_stress_at_peak_MPa']:16.2f} {r['friction_at_peak_mJ']:18.1f}{mark}")
    print(f"passive optimum: {res.optimum.damper_mass:.3f} kg, band peak {res.optimum.band_peak * 1e3:.4f} mm "
          f"at {res.optimum.peak_frequency:.2f} Hz")
    if res.refined_mass is not None:
        print(f"continuous optimum: {res.refined_mass:.3f} kg, band peak {res.refined_band_peak * 1e3:.4f} mm")
    print(f"{len(res.designs)} responses of {res.designs[0].frequencies.size} frequencies in {res.wall_time_s:.1f} s")
    if args.json:
        with open(args.json, "w") as fh:
            json.dump({"designs": rows, "optimum_kg": res.optimum.damper_mass,
                       "refined_optimum_kg": res.refined_mass,
                       "refined_band_peak_mm": None if res.refined_band_peak is None else res.refined_band_peak * 1e3,
                       "wall_time_s": res.wall_time_s}, fh, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
