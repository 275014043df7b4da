"""Benchmark of the physics core against two straightforward references.

Run:  python benchmarks/bench_physics.py   (writes benchmarks/results_physics.json; --out PATH writes elsewhere)

Default model (mass 0.2 kg, 23.5 Hz, 120 N/m, 6 elements per blade, the default substep of
``build_model``). Measured:
* our core: simulated seconds per wall-clock second (median of 7 repeats of 1 s, one env);
* reference (a): scipy.integrate.solve_ivp on the continuous-time equations, the fastest
  of LSODA / BDF / Radau whose tolerance reaches 1 % agreement with our tip amplitude
  over the last 0.4 s of the 1 s response (runs longer than IVP_CAP wall seconds are
  stopped and their cost scaled from the simulated time reached);
* reference (b): fixed-step classical RK4 at its stability-limited step (largest h with
  |R(lambda h)| <= 1 for every eigenvalue of the stuck-state system matrix, R the RK4
  amplification polynomial); it is timed over a shorter span and scaled;
* model build time (``_build.__wrapped__``, bypassing the cache) and peak memory.

Reference equations (both references), with the model's own matrices:
    M q'' + C q' + K q = F f(t) + const_force + e_radial P_act - G' [N_L, T_L, N_R, T_R]
Jenkins element of each face, elastoplastic (return-mapping) form with the slider z as
an ODE state: p, s = gap rows of G q; N = max(kn p + cn p', 0) if p > 0 else 0;
trial T* = kt (s - z) + ct s'; stick if |T*| <= mu N (T = T*, z' = 0); else slip with
sg = sign(T*): T = sg mu N and z' = s' - sg mu kn p' / kt (the consistency condition
that keeps kt (s - z) on the slip surface); an open face relaxes its slider, z' = s'.
P_act = 0 here (the actuator is idle in this benchmark).
"""

from __future__ import annotations

import inspect
import json
import math
import pathlib
import resource
import statistics
import time
import tracemalloc

import numpy as np
from scipy.integrate import solve_ivp

from damper_env.physics import ScenarioParams, advance, build_model, excitation_array, initial_state
from damper_env.physics import model as model_mod

OUT = pathlib.Path(__file__).with_name("results_physics.json")
SUBSTEP = inspect.signature(build_model).parameters["substep"].default
IVP_CAP = 150.0  # wall seconds allowed to one solve_ivp run before it is stopped and scaled


class _Timeout(Exception):
    pass


def make_rhs(model, exc_row):
    n = model.n_dof
    M, K, C, G = model.mass, model.stiffness, model.damping, model.gap_matrix
    Minv = np.linalg.inv(M)
    F = model.load_vectors
    fc = model.const_force
    kc, cc = model.contact_stiffness, model.contact_damping
    mu = model.scenario.damper.friction_coefficient
    om, amp, phl, phr = exc_row
    deadline = [None]

    def forces(q, v, z):
        g = G @ q
        gd = G @ v
        out = np.zeros(4)
        zd = np.zeros(2)
        for f in range(2):
            p, s, pd, sd = g[2 * f], g[2 * f + 1], gd[2 * f], gd[2 * f + 1]
            kn, kt, cn, ct = kc[2 * f], kc[2 * f + 1], cc[2 * f], cc[2 * f + 1]
            N = max(kn * p + cn * pd, 0.0) if p > 0.0 else 0.0
            if N == 0.0:
                T = 0.0
                zd[f] = sd
            else:
                ttr = kt * (s - z[f]) + ct * sd
                if abs(ttr) <= mu * N:
                    T = ttr
                else:
                    sg = math.copysign(1.0, ttr)
                    T = sg * mu * N
                    zd[f] = sd - sg * mu * kn * pd / kt
            out[2 * f] = N
            out[2 * f + 1] = T
        return out, zd

    def rhs(t, y):
        if deadline[0] is not None and time.perf_counter() > deadline[0]:
            raise _Timeout(t)
        q, v, z = y[:n], y[n : 2 * n], y[2 * n :]
        nt, zd = forces(q, v, z)
        load = F[:, 0] * amp * math.cos(om * t + phl) + F[:, 1] * amp * math.cos(om * t + phr)
        acc = Minv @ (load + fc - K @ q - C @ v - G.T @ nt)
        return np.concatenate([v, acc, zd])

    rhs.deadline = deadline
    return rhs


def start_vector(model, st):
    n = model.n_dof
    lay = model.layout
    return np.concatenate([st[0, :n], st[0, n : 2 * n], st[0, lay.z : lay.z + 2]])


def rk4_stable_step(model):
    n = model.n_dof
    G, kc, cc = model.gap_matrix, model.contact_stiffness, model.contact_damping
    Ks = model.stiffness + G.T @ (kc[:, None] * G)
    Cs = model.damping + G.T @ (cc[:, None] * G)
    Minv = np.linalg.inv(model.mass)
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-Minv @ Ks, -Minv @ Cs]])
    lam = np.linalg.eigvals(A)

    def stable(h):
        z = lam * h
        return np.all(np.abs(1 + z + z**2 / 2 + z**3 / 6 + z**4 / 24) <= 1.0 + 1e-12)

    lo, hi = 0.0, 1.0 / np.abs(lam).max() * 10
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if stable(mid) else (lo, mid)
    return lo, lam


def rk4(rhs, y0, h, n_steps):
    y = y0.copy()
    t = 0.0
    out = np.empty((n_steps, y0.size))
    for i in range(n_steps):
        k1 = rhs(t, y)
        k2 = rhs(t + h / 2, y + h / 2 * k1)
        k3 = rhs(t + h / 2, y + h / 2 * k2)
        k4 = rhs(t + h, y + h * k3)
        y = y + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        t += h
        out[i] = y
    return out


def main(argv=None):
    import argparse

    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default=str(OUT),
                    help="where to write the JSON (default: %(default)s, the tracked file the README quotes)")
    out = pathlib.Path(ap.parse_args(argv).out)
    sc = ScenarioParams()
    ex = sc.excitation
    tracemalloc.start()
    t0 = time.perf_counter()
    model_mod._build.__wrapped__(sc, SUBSTEP)
    build_time = time.perf_counter() - t0
    model = build_model(sc, SUBSTEP)
    h = model.substep
    exc = excitation_array(ex.frequency, ex.amplitude, 0.0, ex.interblade_phase, 1)
    n1 = int(round(1.0 / h))
    st = initial_state(model)
    advance(model, st, 0.0, exc, 10)  # compile / load the numba cache
    times = []
    for _ in range(7):
        st = initial_state(model)
        t0 = time.perf_counter()
        _, hist = advance(model, st, 0.0, exc, n1, history=True)
        times.append(time.perf_counter() - t0)
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    ours = statistics.median(times)
    tip = hist[0, :, 0]
    t_ours = h * np.arange(1, n1 + 1)
    win = t_ours > 0.6
    amp_ours = 0.5 * (tip[win].max() - tip[win].min())

    rhs = make_rhs(model, exc[0])
    y0 = start_vector(model, initial_state(model))
    itip = model.tip_dofs[0]
    t_eval = t_ours
    ivp = []
    best = None
    # tolerance ladders: measured earlier, BDF and Radau stay at 5-10 % error down to
    # rtol 1e-5 (the friction discontinuities) and time out below; LSODA converges
    for method, rtols in (("LSODA", (1e-3, 3e-4, 1e-4)), ("BDF", (1e-5,)), ("Radau", (1e-5,))):
        for rtol in rtols:
            t0 = time.perf_counter()
            rhs.deadline[0] = t0 + IVP_CAP
            try:
                sol = solve_ivp(rhs, (0.0, 1.0), y0, method=method, rtol=rtol, atol=rtol * 1e-6, t_eval=t_eval)
            except _Timeout as exc_t:
                t_reached = float(exc_t.args[0])
                wall = time.perf_counter() - t0
                ivp.append(dict(method=method, rtol=rtol, ok=False, timeout=True, sim_reached_s=t_reached,
                                wall=wall, wall_per_sim_s_scaled=wall / max(t_reached, 1e-9)))
                break  # tighter tolerances are slower still
            finally:
                rhs.deadline[0] = None
            wall = time.perf_counter() - t0
            if not sol.success:
                ivp.append(dict(method=method, rtol=rtol, wall=wall, ok=False, msg=sol.message))
                continue
            a = 0.5 * (sol.y[itip, win].max() - sol.y[itip, win].min())
            err = abs(a / amp_ours - 1)
            ivp.append(dict(method=method, rtol=rtol, wall=wall, amp_err=err, nfev=int(sol.nfev), ok=True))
            if err < 0.01:
                if best is None or wall < best["wall"]:
                    best = ivp[-1]
                break

    h_rk, lam = rk4_stable_step(model)
    span = 0.02
    n_rk = int(span / h_rk)
    t0 = time.perf_counter()
    y_rk = rk4(rhs, y0, h_rk, n_rk)
    rk_wall = (time.perf_counter() - t0) * (1.0 / (n_rk * h_rk))
    k_cmp = int(n_rk * h_rk / h)
    ref_tip = np.interp(t_ours[:k_cmp], h_rk * np.arange(1, n_rk + 1), y_rk[:, itip])
    rk_err = np.abs(ref_tip - tip[:k_cmp]).max() / np.abs(tip[:k_cmp]).max()
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0

    res = dict(
        ours_wall_per_sim_s=ours,
        ours_sim_s_per_wall_s=1.0 / ours,
        ours_tip_amplitude_m=amp_ours,
        solve_ivp_runs=ivp,
        solve_ivp_best=best,
        rk4_step_s=h_rk,
        rk4_max_abs_eig=float(np.abs(lam).max()),
        rk4_wall_per_sim_s_scaled=rk_wall,
        rk4_span_s=n_rk * h_rk,
        rk4_tip_max_rel_dev=float(rk_err),
        build_time_s=build_time,
        tracemalloc_peak_MB=peak / 2**20,
        max_rss_MB=rss,
    )
    out.write_text(json.dumps(res, indent=2, default=str))
    print("physics core benchmark (default model, 1 env, 1 core)")
    print(f"{'':34s}{'wall s / sim s':>16s}{'sim s / wall s':>16s}{'x slower':>10s}")
    print(f"{f'ours (exact-exp, h={h:g})':34s}{ours:16.4g}{1 / ours:16.4g}{1.0:10.1f}")
    if best:
        lab = f"solve_ivp {best['method']} rtol={best['rtol']:g}"
        print(f"{lab:34s}{best['wall']:16.4g}{1 / best['wall']:16.4g}{best['wall'] / ours:10.1f}")
    else:
        print(f"solve_ivp: no run reached 1 % within the {IVP_CAP:.0f} s cap (scaled figures below)")
    lab = f"RK4 h={h_rk:.3g} (scaled from {n_rk * h_rk:.3g} s)"
    print(f"{lab:34s}{rk_wall:16.4g}{1 / rk_wall:16.4g}{rk_wall / ours:10.1f}")
    for r in ivp:
        print("  solve_ivp", {k: (f"{v:.3g}" if isinstance(v, float) else v) for k, v in r.items()})
    print(f"RK4: max |eig| {np.abs(lam).max():.3g} 1/s; tip max deviation from ours over {n_rk * h_rk:.3g} s: {100 * rk_err:.3g} %")
    print(f"our steady tip amplitude (0.6-1 s) {amp_ours:.5g} m")
    print(f"model build {build_time:.3f} s; tracemalloc peak {peak / 2**20:.1f} MB; max RSS {rss:.0f} MB")
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
