"""HBM (``damper_env.hbm``) against the time integrator: the table of issue 19, item 3.

References, all by the env's time integrator (``damper_env.physics.core``):

* passive dampers 0.1-0.5 kg (the evaluation's 9 masses) over the evaluation grid
  (``agents.evaluation.frequency_grid``, 48 frequencies), by ``agents.evaluation.
  evaluate_passive``: the evaluation protocol itself (settled start, 3 s, last 1 s);
* the tuned synchronous law's schedule (``agents/tuned_laws.json``) in the per-cycle env
  (``agents.cycle_eval.evaluate_cycle_policy`` with ``constant_policy``), same grid;
* the time integrator started on the HBM orbit (``damper_env.hbm.verify``), which tells
  the HBM's own error apart from the history that selects a stuck face's slider;
* a stuck damper (20 N/m excitation) against the linear frequency-domain solution.

Also the time of a 44-frequency passive response (process time, one core; median of 5).
Writes ``benchmarks/results_hbm.json``.

    python benchmarks/hbm_crosscheck.py
"""

from __future__ import annotations

import json
import math
import pathlib
import time

import numpy as np

from agents.cycle_eval import constant_policy, evaluate_cycle_policy
from agents.evaluation import PASSIVE_MASSES, EvalSettings, evaluate_passive, frequency_grid
from damper_env.hbm import frequency_response, steady_state
from damper_env.hbm.verify import time_response

A, PHI, N0 = 7895.683520871488, 0.5235987755982988, 15791.367041742977  # agents/tuned_laws.json
TUNED = {"mean": N0, "cos": [A * math.cos(PHI)], "sin": [-A * math.sin(PHI)]}


def _pct(a, b):
    return float(100.0 * (a / b - 1.0))


def _compare(hbm_amp, td_amp, freqs, in_band):
    """Errors (%) of the larger blade's amplitude: band peak, largest in and out of band."""
    e = 100.0 * (hbm_amp / td_amp - 1.0)
    i_td = int(np.argmax(np.where(in_band, td_amp, -np.inf)))
    i_hb = int(np.argmax(np.where(in_band, hbm_amp, -np.inf)))
    ib = np.flatnonzero(in_band)
    ob = np.flatnonzero(~in_band)
    j = ib[np.argmax(np.abs(e[ib]))]
    return {
        "band_peak_time_mm": float(td_amp[i_td] * 1e3), "band_peak_frequency_time_hz": float(freqs[i_td]),
        "band_peak_hbm_mm": float(hbm_amp[i_hb] * 1e3), "band_peak_frequency_hbm_hz": float(freqs[i_hb]),
        "band_peak_error_pct": _pct(hbm_amp[i_hb], td_amp[i_td]),
        "at_time_peak_error_pct": float(e[i_td]),
        "max_abs_error_in_band_pct": float(abs(e[j])), "at_hz": float(freqs[j]),
        "max_abs_error_out_of_band_pct": float(np.abs(e[ob]).max()) if ob.size else None,
        "rms_error_pct": float(np.sqrt(np.mean(e**2))),
        "errors_pct": [round(float(x), 3) for x in e],
    }


def passive(freqs, in_band, settings):
    rows = {}
    for m in PASSIVE_MASSES:
        t = time.perf_counter()
        fr = evaluate_passive(m, freqs, in_band, settings)
        t_td = time.perf_counter() - t
        t = time.perf_counter()
        sols = frequency_response(freqs, damper_mass=float(m))
        t_hb = time.perf_counter() - t
        hb = np.array([s.max_tip_amplitude for s in sols])
        row = _compare(hb, fr.tip_amplitude, freqs, in_band)
        i = int(np.argmax(np.where(in_band, fr.tip_amplitude, -np.inf)))
        row.update(
            root_stress_at_peak_error_pct=_pct(sols[i].root_stress_amplitude.max(), fr.root_stress[i]),
            friction_at_peak_time_mJ=float(fr.friction_energy_per_cycle[i].sum() * 1e3),
            friction_at_peak_hbm_mJ=float(sols[i].friction_energy_per_cycle.sum() * 1e3),
            stuck_face_points=int(sum(s.contact["stuck_family"].any() for s in sols)),
            time_bracketed_by_family_range=int(sum(
                s.tip_amplitude_range[:, 0].max() * 0.995 <= a <= s.tip_amplitude_range[:, 1].max() * 1.005
                for s, a in zip(sols, fr.tip_amplitude))),
            converged=bool(all(s.converged for s in sols)),
            jacobian_signs=sorted({s.jacobian_sign for s in sols}),
            wall_time_time_s=round(t_td, 2), wall_time_hbm_s=round(t_hb, 2),
        )
        rows[f"{m:.2f}"] = row
        print(f"passive {m:.2f} kg: band peak {row['band_peak_time_mm']:.4f} mm (time) vs "
              f"{row['band_peak_hbm_mm']:.4f} mm (HBM) {row['band_peak_error_pct']:+.3f} %, max |err| in band "
              f"{row['max_abs_error_in_band_pct']:.3f} % at {row['at_hz']} Hz; {t_td:.1f} s vs {t_hb:.2f} s",
              flush=True)
    return rows


def tuned(freqs, in_band, settings):
    from damper_env.envs.per_cycle import SemiActiveDamperCycleEnv

    env = SemiActiveDamperCycleEnv()
    act = env.action_for_schedule(N0, [TUNED["cos"][0], 0.0], [TUNED["sin"][0], 0.0])
    t = time.perf_counter()
    fr = evaluate_cycle_policy(constant_policy(act), freqs, in_band, settings)
    t_td = time.perf_counter() - t
    t = time.perf_counter()
    sols = frequency_response(freqs, schedule=TUNED)
    t_hb = time.perf_counter() - t
    hb = np.array([s.max_tip_amplitude for s in sols])
    row = _compare(hb, fr.tip_amplitude, freqs, in_band)
    cont = frequency_response(freqs, schedule={**TUNED, "hold": 0.0})
    row["continuous_schedule_band_peak_error_pct"] = _pct(
        max(s.max_tip_amplitude for s, b in zip(cont, in_band) if b), fr.tip_amplitude[in_band].max())
    row["continuous_schedule_max_abs_error_in_band_pct"] = float(np.abs(
        100 * (np.array([s.max_tip_amplitude for s in cont]) / fr.tip_amplitude - 1))[in_band].max())
    w_hb = np.array([s.actuator_work_per_cycle for s in sols])
    row["actuator_work_max_abs_error_mJ"] = float(np.abs(w_hb - fr.actuator_work_per_cycle).max() * 1e3)
    row["actuator_work_range_mJ"] = [float(fr.actuator_work_per_cycle.min() * 1e3),
                                     float(fr.actuator_work_per_cycle.max() * 1e3)]
    row["stuck_face_points"] = int(sum(s.contact["stuck_family"].any() for s in sols))
    row["time_bracketed_by_family_range"] = int(sum(
        s.tip_amplitude_range[:, 0].max() * 0.995 <= a <= s.tip_amplitude_range[:, 1].max() * 1.005
        for s, a in zip(sols, fr.tip_amplitude)))
    row.update(wall_time_time_s=round(t_td, 2), wall_time_hbm_s=round(t_hb, 2),
               converged=bool(all(s.converged for s in sols)))
    print(f"tuned law: band peak {row['band_peak_time_mm']:.4f} mm (time) vs {row['band_peak_hbm_mm']:.4f} mm "
          f"(HBM) {row['band_peak_error_pct']:+.3f} %, max |err| in band {row['max_abs_error_in_band_pct']:.3f} % "
          f"at {row['at_hz']} Hz; continuous schedule (no hold) {row['continuous_schedule_band_peak_error_pct']:+.2f} %",
          flush=True)
    return row


def orbits():
    """The time integrator started on HBM orbits (H = 15): the HBM's own error."""
    cases = [("passive 0.2 kg", 0.2, None, f) for f in (23.0, 23.6, 25.0)]
    cases += [("passive 0.5 kg", 0.5, None, 23.8)]
    cases += [("tuned law", 0.2, TUNED, f) for f in (22.6, 23.3, 24.0, 25.8)]
    cases += [("tuned law, 0.1 ms hold", 0.2, {**TUNED, "hold": 1e-4}, 23.3)]
    out = []
    for name, m, sched, f in cases:
        sol = steady_state(f, damper_mass=m, schedule=sched, harmonics=15)
        hold = 1e-3 if sched is None else sched.get("hold", 1e-3)
        sub = min(5e-4, hold)
        td = time_response(f, damper_mass=m, schedule=sched, start=sol, duration=1.5, window=0.5, substep=sub,
                           control_period=hold)
        row = {"case": name, "frequency_hz": f, "hbm_mm": (sol.tip_amplitude * 1e3).tolist(),
               "time_mm": (td["tip_amplitude"] * 1e3).tolist(),
               "error_pct": [_pct(a, b) for a, b in zip(sol.tip_amplitude, td["tip_amplitude"])],
               "friction_hbm_mJ": float(sol.friction_energy_per_cycle.sum() * 1e3),
               "friction_time_mJ": float(td["friction_energy_per_cycle"].sum() * 1e3)}
        out.append(row)
        print(f"orbit {name} {f} Hz: tips {np.round(row['error_pct'], 3)} %", flush=True)
    return out


def stuck():
    from damper_env.hbm._adapter import scenario_for
    from damper_env.physics.model import assemble

    sc = scenario_for(0.2, 20.0, None)
    M, K, C, G, kc, F, fc, _pd, _ud, _vd, tips = assemble(sc)
    cc = 2.0 * sc.damper.contact_damping_ratio * np.sqrt(kc * sc.damper.mass)
    Ks, Cs = K + G.T @ (kc[:, None] * G), C + G.T @ (cc[:, None] * G)
    ex = sc.excitation
    out = []
    for f in (22.5, 23.8, 25.0, 27.3):
        w = 2 * math.pi * f
        q = np.linalg.solve(Ks - w * w * M + 1j * w * Cs, ex.amplitude * (F[:, 0] + F[:, 1] * np.exp(-1j * ex.interblade_phase)))
        lin = np.abs(q[list(tips)])
        sol = steady_state(f, excitation_amplitude=20.0)
        td = time_response(f, excitation_amplitude=20.0)
        out.append({"frequency_hz": f, "linear_mm": (lin * 1e3).tolist(),
                    "hbm_vs_linear_pct": [_pct(a, b) for a, b in zip(sol.tip_amplitude, lin)],
                    "time_vs_linear_pct": [_pct(a, b) for a, b in zip(td["tip_amplitude"], lin)],
                    "time_slipped": td["slipped"].tolist()})
        print(f"stuck {f} Hz: HBM {np.round(out[-1]['hbm_vs_linear_pct'], 5)} %, time "
              f"{np.round(out[-1]['time_vs_linear_pct'], 3)} %", flush=True)
    return out


def timing(freqs):
    f44 = freqs[:44]
    frequency_response(f44)  # caches
    res = {}
    for m in (0.2, 0.4):
        ts = []
        for _ in range(5):
            t = time.process_time()
            frequency_response(f44, damper_mass=m)
            ts.append(time.process_time() - t)
        res[f"{m:.1f} kg"] = {"median_s": float(np.median(ts)), "all_s": [round(x, 3) for x in ts]}
    print(f"44-frequency passive response, process time, median of 5: {res}", flush=True)
    return res


def main(out_path=None):
    freqs, in_band = frequency_grid()
    settings = EvalSettings()
    t0 = time.perf_counter()
    out = {
        "settings": {"grid": "agents.evaluation.frequency_grid()", "n_frequencies": int(freqs.size),
                     "protocol": "settled start, 3 s, last 1 s, larger blade's absolute tip (half peak-to-peak)",
                     "hbm": "defaults: H = 7, N = 256 (1024 once a face opens)"},
        "passive": passive(freqs, in_band, settings),
        "tuned_synchronous_law": tuned(freqs, in_band, settings),
        "orbit_started_time_integration": orbits(),
        "stuck_damper_20_N_per_m": stuck(),
        "timing_44_frequency_passive_response": timing(freqs),
    }
    out["wall_time_s"] = round(time.perf_counter() - t0, 1)
    path = pathlib.Path(out_path) if out_path else pathlib.Path(__file__).with_name("results_hbm.json")
    path.write_text(json.dumps(out, indent=1))
    print(f"wrote {path} in {out['wall_time_s']} s")


if __name__ == "__main__":
    import argparse

    ap = argparse.ArgumentParser(description=(__doc__ or "").strip().splitlines()[0])
    ap.add_argument("--out", default=None, help="where to write the results (default: benchmarks/results_hbm.json)")
    main(ap.parse_args().out)
