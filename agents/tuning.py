"""Documented grid search of the classical laws' parameters.

``python -m agents.tuning`` evaluates every candidate on a tuning grid of frequencies
(coarser than the evaluation grid, 0.25 Hz through the resonance) and writes the
band-peak tip amplitude of every candidate and the winner of each law to
``agents/tuned_laws.json``, which ``evaluate.py`` reads. Loads are in N.
"""

from __future__ import annotations

import argparse
import itertools
import json
import time
from pathlib import Path

import numpy as np

from .controllers import CLASSICAL_LAWS
from .evaluation.protocol import EvalSettings, centrifugal_load_per_kg
from .evaluation.rollouts import evaluate_controller

__all__ = ["search_space", "reduced_space", "tune", "TUNED_PATH", "load_tuned", "tuned_env_kwargs", "tuned_path_for"]

TUNED_PATH = Path(__file__).with_name("tuned_laws.json")


def search_space(env_kwargs=None) -> dict:
    """Candidate parameters of each law (loads expressed via equivalent damper masses: the
    centrifugal load per kg of the env's scenario times a mass). With ``actuation="brake"``
    the loads are clamp forces, and a constant clamp is a law of its own (``constant_load``:
    with the force actuator a constant load is a passive design, swept as one)."""
    per_kg = centrifugal_load_per_kg(env_kwargs)
    kg = lambda m: float(m * per_kg)  # noqa: E731
    brake = (env_kwargs or {}).get("actuation") == "brake"
    constant = {"constant_load": [{"load": kg(m)} for m in (0.025, 0.05, 0.1, 0.15, 0.2, 0.3, 0.4, 0.6)],
                "clipped_optimal_brake": [
                    {"on": kg(on), "off": kg(off), "phase": float(p)}
                    for on, off, p in itertools.product([0.2, 0.3, 0.5], [0.0, 0.1],
                                                        np.linspace(0, 2 * np.pi, 8, endpoint=False))]}
    return {**(constant if brake else {}),
        "lyapunov_switching": [
            {"high": kg(h), "low": kg(lo)}
            for h, lo in itertools.product([0.2, 0.25, 0.3, 0.35, 0.5, 0.6], [0.0, 0.1, 0.15, 0.2])
            if lo < h
        ],
        "homogeneous_friction": [
            {"offset": kg(o), "gain": kg(g)}
            for o, g in itertools.product([0.0, 0.1, 0.15, 0.2], [0.05, 0.1, 0.2, 0.4])
        ],
        "synchronous_modulation": [
            {"mean": kg(m), "amplitude": kg(a), "phase": float(p)}
            for m, a, p in itertools.product(
                [0.25, 0.3, 0.35, 0.4, 0.45, 0.5], [0.05, 0.1, 0.15, 0.2, 0.25, 0.3],
                np.linspace(0, 2 * np.pi, 12, endpoint=False)
            )
        ],
        "twice_per_cycle": [
            {"mean": kg(m), "amplitude": kg(a), "phase": float(p)}
            for m, a, p in itertools.product(
                [0.2, 0.3, 0.4], [0.05, 0.1, 0.2], np.linspace(0, 2 * np.pi, 8, endpoint=False)
            )
        ],
        "stick_release": [
            {"high": kg(h), "low": kg(lo), "threshold": float(t)}
            for h, lo, t in itertools.product([0.3, 0.5], [0.0, 0.1, 0.2], [0.25, 0.5, 1.0])
        ],
    }


def reduced_space(env_kwargs=None) -> dict:
    """A coarse subset of ``search_space`` (about a quarter of the candidates) for a quick
    tuning: every law, fewer loads and phases."""
    full = search_space(env_kwargs)
    per_kg = centrifugal_load_per_kg(env_kwargs)
    near = lambda x, ms: any(abs(x - m * per_kg) < 1e-6 * per_kg for m in ms)  # noqa: E731
    phases4 = np.linspace(0, 2 * np.pi, 4, endpoint=False)
    on_grid = lambda p: np.min(np.abs(np.angle(np.exp(1j * (p - phases4))))) < 1e-9  # noqa: E731
    return {
        **({k: full[k] for k in ("constant_load", "clipped_optimal_brake") if k in full}),
        "lyapunov_switching": [c for c in full["lyapunov_switching"] if near(c["high"], [0.2, 0.3, 0.5])],
        "homogeneous_friction": [c for c in full["homogeneous_friction"] if near(c["gain"], [0.05, 0.2])],
        "synchronous_modulation": [c for c in full["synchronous_modulation"]
                                   if near(c["mean"], [0.3, 0.4]) and near(c["amplitude"], [0.1, 0.2])
                                   and on_grid(c["phase"])],
        "twice_per_cycle": [c for c in full["twice_per_cycle"]
                                       if near(c["amplitude"], [0.1, 0.2]) and on_grid(c["phase"])],
        "stick_release": [c for c in full["stick_release"] if near(c["low"], [0.0, 0.2])],
    }


def tuning_grid():
    f = np.concatenate([np.arange(22.5, 25.01, 0.25), [26.0, 27.3, 28.5]])
    return f, np.ones(f.size, bool)


def tune(settings: EvalSettings | None = None, progress: bool = True, env_kwargs=None, space=None) -> dict:
    """Grid-search every law on the tuning grid in the env built with ``env_kwargs``; the
    objective is the band peak of the absolute tip amplitude (``agents.evaluation``).
    ``space``: {law: candidates} (default ``search_space(env_kwargs)``)."""
    settings = settings or EvalSettings(duration=2.5, window=0.8)
    freqs, in_band = tuning_grid()
    out = {"settings": {"duration_s": settings.duration, "window_s": settings.window,
                        "frequencies_hz": freqs.tolist(), "metric": "absolute tip, half peak-to-peak"},
           "env_kwargs": dict(env_kwargs or {}), "laws": {}}
    space = search_space(env_kwargs) if space is None else space
    total = sum(len(v) for v in space.values())
    try:
        from tqdm import tqdm

        bar = tqdm(total=total, desc="tuning", disable=not progress)
    except ImportError:  # pragma: no cover
        bar = None
    for law, cands in space.items():
        rows = []
        for p in cands:
            fr = evaluate_controller(CLASSICAL_LAWS[law](**p), freqs, in_band, settings, env_kwargs)
            rows.append({"params": p, "band_peak_tip_amplitude_m": fr.band_peak})
            if bar is not None:
                bar.update(1)
        best = min(rows, key=lambda r: r["band_peak_tip_amplitude_m"])
        out["laws"][law] = {"best": best, "candidates": rows}
    if bar is not None:
        bar.close()
    return out


def load_tuned(path: Path = TUNED_PATH) -> dict:
    """{law: params} of the tuned laws."""
    data = json.loads(Path(path).read_text())
    return {k: v["best"]["params"] for k, v in data["laws"].items()}


def tuned_path_for(env_kwargs) -> Path:
    """The ``agents/tuned_laws*.json`` whose laws were tuned in the physics of ``env_kwargs``
    (``agents.evaluation.models.physics_identity``), else the default ``TUNED_PATH``."""
    from .evaluation.models import physics_identity

    want = physics_identity(env_kwargs or {})
    return next((p for p in sorted(TUNED_PATH.parent.glob("tuned_laws*.json"))
                 if physics_identity(tuned_env_kwargs(p)) == want), TUNED_PATH)


def tuned_env_kwargs(path: Path = TUNED_PATH) -> dict:
    """The env arguments the laws of ``path`` were tuned in ({} = the default env)."""
    return dict(json.loads(Path(path).read_text()).get("env_kwargs") or {})


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--out", default=str(TUNED_PATH))
    ap.add_argument("--env-kwargs", nargs="*", default=[], metavar="K=V",
                    help="env arguments to tune in, e.g. actuation=dissipative")
    ap.add_argument("--reduced", action="store_true", help="the coarse grid of reduced_space")
    ap.add_argument("--laws", nargs="*", default=None, metavar="LAW",
                    help="tune only these laws and merge them into --out, keeping its other laws "
                         "(which must have been tuned in the same env arguments)")
    args = ap.parse_args(argv)
    from .training.hyperparams import parse_kv

    env_kwargs = parse_kv(args.env_kwargs, "--env-kwargs")
    space = reduced_space(env_kwargs) if args.reduced else search_space(env_kwargs)
    if args.laws is not None:
        unknown = sorted(set(args.laws) - set(space))
        if unknown or not args.laws:
            raise SystemExit(f"error: --laws {args.laws} must name laws among {sorted(space)}")
        space = {k: v for k, v in space.items() if k in args.laws}
    t = time.time()
    res = tune(env_kwargs=env_kwargs, space=space)
    if args.reduced:
        res["grid"] = "reduced"
    res["wall_time_s"] = round(time.time() - t, 1)
    if args.laws is not None and Path(args.out).exists():
        old = json.loads(Path(args.out).read_text())
        if dict(old.get("env_kwargs") or {}) != dict(env_kwargs):
            raise SystemExit(f"error: {args.out} was tuned in env_kwargs {old.get('env_kwargs')}, not {env_kwargs}")
        old["laws"].update(res["laws"])
        old.setdefault("wall_time_s_per_law_batch", []).append({"laws": args.laws, "wall_time_s": res["wall_time_s"]})
        res = old
    Path(args.out).write_text(json.dumps(res, indent=1))
    for law, v in res["laws"].items():
        print(f"{law}: {v['best']['params']} -> band peak {v['best']['band_peak_tip_amplitude_m'] * 1e3:.3f} mm")


if __name__ == "__main__":
    main()
