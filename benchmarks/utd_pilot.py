"""A pilot of fewer gradient steps per decision (issue 20): one seed of the envelope default
before the identifying table (``agents/hyperparams/sac_envelope_asymmetric.yml``) at 4 training
envs against that run's committed seed 0, across the envelope grid.

    python train.py --algo sac --conf-file agents/hyperparams/sac_envelope_asymmetric.yml --seed 0 \\
        --n-envs 4 --log-dir logs_utd   # 4 envs, 1 gradient step per vector step
    python benchmarks/utd_pilot.py --pilot logs_utd/sac/SemiActiveDamperCycle-v0_seed0_*/model.zip

With ``n_envs: 4`` and the YAML's ``train_freq: 1, gradient_steps: 1`` SAC takes one gradient
step per 4 decisions (update-to-data ratio 1/4 instead of 1), the cheapest way to the
issue's 3 minutes. Each model runs the evaluation protocol on the standard grid at the
nominal point and at the 8 interpolation contexts of ``docs/results/envelope/summary.json``
(``evaluate_model`` with the context pinned); the band peak is divided by that context's
passive optimum as recorded there. One seed is a pilot, not a result: it can only show a
large loss. Writes ``benchmarks/results_utd_pilot.json`` with both models' ``wall_time_s``.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np
import yaml

from agents.evaluation.models import evaluate_model
from agents.evaluation.protocol import EvalSettings, frequency_grid

ROOT = Path(__file__).resolve().parents[1]
ENVELOPE = ROOT / "docs/results/envelope/summary.json"
DEFAULT = ROOT / "docs/results/models_envelope/sac_seed0/model.zip"
OUT = Path(__file__).with_name("results_utd_pilot.json")


def per_context(path: Path, contexts: list, freqs, in_band, settings) -> dict:
    out = {}
    for c in contexts:
        fr = evaluate_model(str(path), freqs, in_band, settings, path.parent.name, context=c["given"])
        out[c["label"]] = {"split": c["split"], "band_peak_m": fr.band_peak,
                           "vs_passive_optimum_pct": 100.0 * (fr.band_peak / c["passive_optimum_band_peak_m"] - 1.0)}
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--pilot", type=Path, required=True, help="model.zip of the 4-env run")
    ap.add_argument("--default", type=Path, default=DEFAULT, help="model.zip of the default run's same seed")
    ap.add_argument("--out", type=Path, default=OUT)
    args = ap.parse_args(argv)
    contexts = [c for c in json.loads(ENVELOPE.read_text())["contexts"] if c["split"] in ("nominal", "interpolation")]
    freqs, in_band = frequency_grid()
    settings = EvalSettings()
    res = {"command": f"python benchmarks/utd_pilot.py --pilot {args.pilot}", "models": {}}
    for key, path in (("pilot_4_envs", args.pilot), ("default", args.default)):
        cfg = yaml.safe_load((path.parent / "config.yml").read_text())
        rows = per_context(path, contexts, freqs, in_band, settings)
        interp = [r["vs_passive_optimum_pct"] for r in rows.values() if r["split"] == "interpolation"]
        res["models"][key] = {"path": str(path), "n_envs": cfg.get("n_envs"), "seed": cfg.get("seed"),
                              "wall_time_s": cfg.get("wall_time_s"), "timesteps_done": cfg.get("timesteps_done"),
                              "contexts": rows, "interpolation_mean_pct": float(np.mean(interp))}
        print(f"{key}: n_envs {cfg.get('n_envs')}, {cfg.get('wall_time_s')} s; "
              + ", ".join(f"{k} {r['vs_passive_optimum_pct']:+.1f} %" for k, r in rows.items())
              + f"; interpolation mean {np.mean(interp):+.1f} %")
    args.out.write_text(json.dumps(res, indent=1))
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
