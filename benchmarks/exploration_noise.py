"""What SAC's exploration noise does to the return of a sharp optimum (issue 23, item 2).

    python benchmarks/exploration_noise.py [--out benchmarks/results_exploration_noise.json]

SAC learns the value of its stochastic policy: during training every decision's action is
``tanh(mu + sigma * eps)``, and the critic, hence the policy's mean, is fitted to the return
under that noise. This plays, on the nominal-only run's 8 evaluation episodes of seed 0 (its
reward, the nominal point), each policy with Gaussian noise of a fixed standard deviation
``sigma`` added before the squashing, as SAC samples, for several ``sigma`` and 3 noise
seeds:

* the lookup table (``optimal_schedule_table``; the zero residual of ``feedforward="lookup"``,
  the residual pilots' starting point), with the default reward and with ``reward_blades="max"``
  (the reward of the ``maxblade`` pilots);
* the committed nominal-only SAC models (``docs/results/models/sac_seed*``);
* each pilot of ``docs/results/learning_pilots`` trained at the nominal point, in its own env
  (the residual pilots' noise is on the residual, as in their training).

It also reports each SAC model's own sampling (``deterministic=False``) and the medians over
its evaluation observations of its actor's standard deviation and of its deterministic action,
per action entry (the first sets the mean load, ``(a0 + 1) / 2`` of the actuator's limit).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np
import yaml

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

SIGMAS = (0.0, 0.03, 0.1, 0.2, 0.3)
NOISE_SEEDS = 3
EPISODES = 8
MODELS = ROOT / "docs" / "results" / "models"
#: the env arguments of the nominal-only run (its config.yml), whose seed-0 evaluation episodes are used
NOMINAL_KWARGS = yaml.safe_load((MODELS / "sac_seed0" / "config.yml").read_text())["env_kwargs"]


def _config(model_path) -> dict:
    """The config.yml of the run that saved ``model_path``."""
    return yaml.safe_load((Path(model_path).parent / "config.yml").read_text())


class Noisy:
    """A policy's deterministic action, pushed back through atanh, plus N(0, sigma^2), squashed."""

    def __init__(self, base, sigma: float, seed: int):
        self.base, self.sigma, self.rng = base, sigma, np.random.default_rng(seed)

    def predict(self, obs, state=None, episode_start=None, deterministic=True):
        a = self.base.predict(obs, deterministic=True)[0]
        u = np.arctanh(np.clip(a, -1.0 + 1e-6, 1.0 - 1e-6))
        return np.tanh(u + self.sigma * self.rng.standard_normal(u.shape)), None


def _row(args) -> dict:
    import torch
    from stable_baselines3.common.evaluation import evaluate_policy

    from agents import training
    from agents.policies import ConstantPolicy

    torch.set_num_threads(1)
    label, path, kwargs = args
    seed = 0 + training.EVAL_SEED_OFFSET

    def venv():
        return training.make_envs(2, seed, kwargs, "native", evaluation=True,
                                  env_id="damper_env/SemiActiveDamperCycle-v0")[0]

    def ret(policy, deterministic=True) -> float:
        return float(evaluate_policy(policy, venv(), n_eval_episodes=EPISODES, deterministic=deterministic,
                                     warn=False)[0])

    model = None if path is None else training.algo_class(_config(path)["algo"]).load(path, device="cpu")
    base = model if model is not None else ConstantPolicy(np.zeros(venv().action_space.shape[0]))  # the table
    out = {"label": label, "model": path, "env_kwargs": kwargs, "noise": {}}
    for s in SIGMAS:
        reps = [ret(Noisy(base, s, k)) for k in range(1 if s == 0 else NOISE_SEEDS)]
        out["noise"][f"{s:g}"] = {"mean_return": float(np.mean(reps)), "returns": reps}
    if model is not None:
        out["own_sampling_returns"] = [ret(_Seeded(model, k), deterministic=False) for k in range(NOISE_SEEDS)]
        out["own_sampling_mean_return"] = float(np.mean(out["own_sampling_returns"]))
        std, act = _actor_stats(model, venv())
        out["actor_std_median"], out["action_median"] = std.tolist(), act.tolist()
    return out


class _Seeded:
    """A model's own stochastic sampling, with torch seeded for a reproducible draw."""

    def __init__(self, model, seed: int):
        self.model, self.seed, self.started = model, seed, False

    def predict(self, obs, state=None, episode_start=None, deterministic=False):
        import torch
        if not self.started:
            torch.manual_seed(self.seed)
            self.started = True
        return self.model.predict(obs, deterministic=deterministic)


def _actor_stats(model, venv) -> tuple[np.ndarray, np.ndarray]:
    """Medians over one evaluation episode per env of the actor's sigma and of its deterministic action."""
    import torch
    model.policy.set_training_mode(False)  # as predict does: a critic or actor with batch norm (CrossQ) reads, not learns
    obs, stds, acts = venv.reset(), [], []
    for _ in range(48):
        with torch.no_grad():
            _, log_std, _ = model.policy.actor.get_action_dist_params(torch.as_tensor(obs, dtype=torch.float32))
        stds.append(log_std.exp().numpy())
        act = model.predict(obs, deterministic=True)[0]
        acts.append(act)
        obs = venv.step(act)[0]
    return np.median(np.concatenate(stds), axis=0), np.median(np.concatenate(acts), axis=0)


def _jobs() -> list:
    jobs = [("lookup table (zero residual)", None, {**NOMINAL_KWARGS, "feedforward": "lookup"}),
            ("lookup table, reward_blades=max", None,
             {**NOMINAL_KWARGS, "feedforward": "lookup", "reward_blades": "max"})]
    for p in sorted(MODELS.glob("sac_seed*/model.zip"),
                    key=lambda p: int(p.parent.name.removeprefix("sac_seed"))):
        jobs.append((f"SAC nominal-only run, {p.parent.name}", str(p), NOMINAL_KWARGS))
    for p in sorted((ROOT / "docs" / "results" / "learning_pilots").glob("*/model.zip")):
        kw = _config(p)["env_kwargs"]
        if not kw.get("contexts"):
            jobs.append((f"pilot {p.parent.name}", str(p), kw))
    return jobs


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=(__doc__ or "").strip().splitlines()[0])
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "results_exploration_noise.json"))
    ap.add_argument("--workers", type=int, default=2)
    args = ap.parse_args(argv)
    t0 = time.time()
    with ProcessPoolExecutor(args.workers) as ex:
        rows = list(ex.map(_row, _jobs()))
    for r in rows:
        print(f"{r['label']:<50}", " ".join(f"{s}: {v['mean_return']:7.1f}" for s, v in r["noise"].items()),
              f"own: {r.get('own_sampling_mean_return', float('nan')):7.1f}", flush=True)
    out = {"sigmas": list(SIGMAS), "noise_seeds": NOISE_SEEDS, "episodes": EPISODES, "rows": rows,
           "wall_time_s": round(time.time() - t0, 1)}
    Path(args.out).write_text(json.dumps(out, indent=1))
    print(f"wrote {args.out} in {out['wall_time_s']} s")
    return out


if __name__ == "__main__":
    main()
