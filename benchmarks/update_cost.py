"""Cost of one gradient step of the learners that train the per-cycle env (issue 20, item 3).

    python benchmarks/update_cost.py   (needs sb3-contrib: pip install -e ".[contrib]"; 1-2 min)

SAC with the hyperparameters and env arguments of the nominal-only run (its
``docs/results/models/sac_seed0/config.yml``: ``MlpPolicy`` with [64, 64] nets) and CrossQ with
``agents/hyperparams/crossq.yml``, each built as ``train.py`` builds it (``build_model``) on
the per-cycle env at the nominal point, one torch thread. Each fills its replay buffer with
the same 1200 decisions of random actions (``learn`` before ``learning_starts``), then
``model.train(gradient_steps=200)`` is timed, the two in turn, 5 repeats; reported: the
median milliseconds per gradient step of each and their ratio (one run: the machine is
shared). The env's own decision is not in it (``benchmarks/bench_cycle.py`` times that).
Writes ``benchmarks/results_update_cost.json``.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import time
from pathlib import Path

OUT = Path(__file__).with_name("results_update_cost.json")
NOMINAL_RUN = Path(__file__).resolve().parents[1] / "docs" / "results" / "models" / "sac_seed0" / "config.yml"


def build(algo: str, hp: dict, env_kwargs: dict):
    from agents import training

    venv, _ = training.make_envs(1, 0, env_kwargs, "native")
    model = training.build_model(algo, venv, 0, hp)
    model.learn(1200)  # random actions into the buffer until learning_starts (1000), then 200 updates
    return model


def per_step(model, n: int) -> float:
    t0 = time.perf_counter()
    model.train(gradient_steps=n, batch_size=model.batch_size)
    return (time.perf_counter() - t0) / n


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", type=Path, default=OUT)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--steps", type=int, default=200)
    args = ap.parse_args(argv)
    import torch

    torch.set_num_threads(1)
    import yaml

    from agents import training

    nominal = yaml.safe_load(NOMINAL_RUN.read_text())
    crossq = training.load_hyperparams("crossq", {})
    models = {"sac": build("sac", nominal["hyperparams"], nominal["env_kwargs"]),
              "crossq": build("crossq", crossq, crossq["env_kwargs"])}
    load0 = os.getloadavg()[0]
    times = {k: [] for k in models}
    for r in range(args.repeats):
        order = list(models) if r % 2 == 0 else list(reversed(models))
        for k in order:
            times[k].append(per_step(models[k], args.steps))
    med = {k: statistics.median(v) for k, v in times.items()}
    res = {
        "ms_per_gradient_step": {k: v * 1e3 for k, v in med.items()},
        "ms_per_gradient_step_all": {k: [t * 1e3 for t in v] for k, v in times.items()},
        "crossq_over_sac": med["crossq"] / med["sac"],
        "gradient_steps_per_repeat": args.steps,
        "repeats": args.repeats,
        "load_average_before_after": [load0, os.getloadavg()[0]],
        "timestamp": time.strftime("%Y-%m-%dT%H:%M:%S"),
    }
    args.out.write_text(json.dumps(res, indent=1))
    print(f"ms per gradient step: SAC {res['ms_per_gradient_step']['sac']:.2f}, CrossQ "
          f"{res['ms_per_gradient_step']['crossq']:.2f} ({res['crossq_over_sac']:.2f}x); wrote {args.out}")
    return res


if __name__ == "__main__":
    main()
