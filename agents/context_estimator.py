"""The context estimator of ``feedforward="identify_lookup"``: learn, in simulation, the context
(excitation level, mu, contact stiffness) from the first cycles' response to the nominal table.

    python -m agents.context_estimator     # writes damper_env/envs/data/context_estimator.json (about 12 min on 2 cores)

At ``N_TRAIN`` contexts of the envelope (a scrambled Sobol sequence over ``ENVELOPE``, log-uniform
in the excitation and the stiffness, uniform in mu), each at ``N_FREQUENCIES`` frequencies drawn
uniformly over ``BAND`` (so off every evaluation grid, almost surely), the per-cycle env starts
settled under its passive load and plays the nominal table (``feedforward="lookup"``, the zero
action) for ``ID_CYCLES`` decisions. The observations of the reset's cycle and of those decisions
(``ContextEstimator.inputs``) are the input, the context the target: log(A / A_ref), mu,
log(k / k_ref). A network of two hidden layers of ``HIDDEN`` (SiLU) is fitted to them by Adam on
the mean square of the standardised targets (torch, one thread, seeded), and judged on ``N_TEST``
other contexts drawn the same way (another Sobol seed). Nothing of the evaluation enters: not its
contexts, not its frequencies, not its protocol beyond the settled start.

Why it can work: under a constant load the friction damper's steady response depends on mu and
the level nearly only through mu P / A (the level-adaptive table's estimate confounds them), but
the transient from the passive load to the table's modulated schedule does not; the table moves
the normal load, and the normal load's share of the response scales with mu, not with the level.
"""

from __future__ import annotations

import argparse
import json
import math
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

from damper_env.envs.contexts import ENVELOPE, nominal_context
from damper_env.envs.cycle_vector import DamperCycleVectorEnv
from damper_env.envs.feedforward import CONTEXT_ESTIMATOR_PATH, ESTIMATED_CONTEXT, ID_CYCLES, ContextEstimator
from damper_env.physics.params import ScenarioParams

__all__ = ["BAND", "N_TRAIN", "N_TEST", "N_FREQUENCIES", "HIDDEN", "sample_contexts", "first_cycles", "collect",
           "fit", "main"]

#: frequencies of the estimator, Hz: the resonance, where the library's tables differ from the nominal one
BAND = (22.4, 25.1)
#: training and test contexts, and frequencies per context
N_TRAIN, N_TEST, N_FREQUENCIES = 512, 128, 52
#: Sobol seeds of the training and test contexts (the frequencies' RNG takes the same seed)
TRAIN_SEED, TEST_SEED = 11, 12
#: width of the two hidden layers; Adam's epochs, batch and learning rate (cosine to 0)
HIDDEN, EPOCHS, BATCH, LEARNING_RATE = 128, 300, 256, 1e-3


def sample_contexts(n: int, seed: int) -> list[dict]:
    """``n`` contexts of ``ENVELOPE`` (scrambled Sobol, ``seed``): the excitation and the stiffness
    log-uniform, mu uniform."""
    from scipy.stats import qmc

    u = qmc.Sobol(len(ESTIMATED_CONTEXT), seed=seed).random(n)
    out = []
    for row in u:
        c = {}
        for x, name in zip(row, ESTIMATED_CONTEXT):
            lo, hi = ENVELOPE[name]
            c[name] = float(lo + x * (hi - lo)) if name == "friction_coefficient" else float(
                math.exp(math.log(lo) + x * math.log(hi / lo)))
        out.append(c)
    return out


def first_cycles(ctx: dict, freqs) -> np.ndarray:
    """The observations (len(freqs), ID_CYCLES + 1, obs) of the reset's cycle and the first
    ID_CYCLES decisions under the nominal table at context ``ctx``, one env per frequency."""
    n = len(freqs)
    venv = DamperCycleVectorEnv(num_envs=n, max_episode_steps=None, contexts=ctx, feedforward="lookup")
    venv.reset_many([0] * n, [{"excitation_frequency": float(f)} for f in freqs])
    obs = [venv.observe().astype(float)]
    for _ in range(ID_CYCLES):
        o, *_ = venv.step(np.zeros((n, venv.batch.n_agent)))
        obs.append(o.astype(float))
    return np.stack(obs, axis=1)


def _collect_one(args) -> tuple[np.ndarray, np.ndarray]:
    ctx, freqs = args
    return ContextEstimator.inputs(first_cycles(ctx, freqs), freqs), freqs


def collect(n: int, seed: int, workers: int = 2) -> tuple[np.ndarray, np.ndarray]:
    """(inputs (n * N_FREQUENCIES, n_in), targets (n * N_FREQUENCIES, 3)) at ``n`` contexts."""
    ctxs = sample_contexts(n, seed)
    rng = np.random.default_rng(seed)
    freqs = [rng.uniform(*BAND, N_FREQUENCIES) for _ in ctxs]
    with ProcessPoolExecutor(workers) as ex:
        xs = [x for x, _ in ex.map(_collect_one, zip(ctxs, freqs))]
    ref = nominal_context(ScenarioParams())
    y = np.array([[math.log(c["excitation_amplitude"] / ref["excitation_amplitude"]), c["friction_coefficient"],
                   math.log(c["contact_stiffness"] / ref["contact_stiffness"])] for c in ctxs])
    return np.concatenate(xs), np.repeat(y, N_FREQUENCIES, axis=0)


def fit(x: np.ndarray, y: np.ndarray, seed: int = 0) -> dict:
    """The network fitted to (x, y): its layers and the standardisation, as the file stores them."""
    import torch

    torch.set_num_threads(1)
    torch.manual_seed(seed)
    xm, xs = x.mean(0), x.std(0) + 1e-9
    ym, ys = y.mean(0), y.std(0)
    a = torch.tensor((x - xm) / xs, dtype=torch.float32)
    t = torch.tensor((y - ym) / ys, dtype=torch.float32)
    net = torch.nn.Sequential(torch.nn.Linear(a.shape[1], HIDDEN), torch.nn.SiLU(), torch.nn.Linear(HIDDEN, HIDDEN),
                              torch.nn.SiLU(), torch.nn.Linear(HIDDEN, y.shape[1]))
    opt = torch.optim.Adam(net.parameters(), LEARNING_RATE)
    sched = torch.optim.lr_scheduler.CosineAnnealingLR(opt, EPOCHS)
    gen = torch.Generator().manual_seed(seed)
    for _ in range(EPOCHS):
        perm = torch.randperm(len(a), generator=gen)
        for i in range(0, len(a), BATCH):
            idx = perm[i : i + BATCH]
            loss = ((net(a[idx]) - t[idx]) ** 2).mean()
            opt.zero_grad()
            loss.backward()
            opt.step()
        sched.step()
    lin = [m for m in net if isinstance(m, torch.nn.Linear)]
    f32 = lambda t: [float(f"{v:.9g}") for v in t.ravel()]  # noqa: E731  (float32, exactly: 9 digits)
    return {"layers": [[np.reshape(f32(m.weight.detach().numpy().T), m.weight.T.shape).tolist(),
                        f32(m.bias.detach().numpy())] for m in lin],
            "x_mean": xm.tolist(), "x_std": xs.tolist(), "y_mean": ym.tolist(), "y_std": ys.tolist()}


def _errors(est: ContextEstimator, x: np.ndarray, y: np.ndarray) -> dict:
    """RMS and largest error of each output on (x, y), in the estimator's units."""
    e = est.outputs(x) - y
    names = ("log_excitation", "friction_coefficient", "log_contact_stiffness")
    return {n: {"rms": float(np.sqrt(np.mean(e[:, i] ** 2))), "max": float(np.abs(e[:, i]).max()),
                "p95": float(np.quantile(np.abs(e[:, i]), 0.95))} for i, n in enumerate(names)}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m agents.context_estimator", description=(__doc__ or "").splitlines()[0])
    ap.add_argument("--out", default=str(CONTEXT_ESTIMATOR_PATH), help="where to write it (default: %(default)s)")
    ap.add_argument("--workers", type=int, default=2, help="processes of the simulations (default: %(default)s)")
    args = ap.parse_args(argv)
    if args.workers < 1:
        ap.error(f"--workers={args.workers} must be at least 1")
    t0 = time.time()
    xa, ya = collect(N_TRAIN, TRAIN_SEED, args.workers)
    xb, yb = collect(N_TEST, TEST_SEED, args.workers)
    t_sim = time.time() - t0
    d = fit(xa, ya)
    ref = nominal_context(ScenarioParams())
    d.update(band_hz=list(BAND), id_cycles=ID_CYCLES,
             reference={k: ref[k] for k in ("excitation_amplitude", "contact_stiffness")},
             training={"contexts": N_TRAIN, "test_contexts": N_TEST, "frequencies_per_context": N_FREQUENCIES,
                       "seeds": [TRAIN_SEED, TEST_SEED], "hidden": HIDDEN, "epochs": EPOCHS,
                       "simulation_s": round(t_sim, 1), "wall_time_s": None})
    layers = tuple((np.array(w), np.array(b)) for w, b in d["layers"])
    est = ContextEstimator(layers, *(np.array(d[k]) for k in ("x_mean", "x_std", "y_mean", "y_std")), BAND,
                           (ref["excitation_amplitude"], ref["contact_stiffness"]))
    d["training"]["train_error"] = _errors(est, xa, ya)
    d["training"]["test_error"] = _errors(est, xb, yb)
    d["training"]["wall_time_s"] = round(time.time() - t0, 1)
    Path(args.out).write_text(json.dumps(d))
    te = d["training"]["test_error"]
    print(f"wrote {args.out} in {d['training']['wall_time_s']} s; held-out RMS error: level "
          f"{100 * te['log_excitation']['rms']:.1f} % (log), mu {te['friction_coefficient']['rms']:.4f}, stiffness "
          f"{100 * te['log_contact_stiffness']['rms']:.1f} % (log)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
