"""train.py records the passive damper's return on the evaluation episodes, and the
evaluation env replays the same episodes at every evaluation."""

from __future__ import annotations

import sys
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import yaml

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

import damper_env  # noqa: E402
import train  # noqa: E402
from agents import training  # noqa: E402

CYCLE = damper_env.CYCLE_ENV_ID


def _by_hand(env_id, env_kwargs, seed, n_envs=2):
    """Mean passive return of the first episode of each of ``n_envs`` single envs seeded
    seed, seed + 1, ... (make_vec_env's seeding), with no SB3 in the loop."""
    out = []
    for i in range(n_envs):
        env = gym.make(env_id, **env_kwargs)
        env.reset(seed=seed + i)
        a = env.unwrapped.passive_action()
        total, done = 0.0, False
        while not done:
            _, r, term, trunc, _ = env.step(a)
            total += r
            done = term or trunc
        out.append(total)
    return float(np.mean(out))


def test_passive_eval_return_matches_a_hand_rollout():
    kw = {"resonance_fraction": 0.5}
    venv, _ = training.make_envs(2, 10_007, kw, "native", evaluation=True, env_id=CYCLE)
    got = training.passive_eval_return(CYCLE, kw, venv, 2)
    assert got == pytest.approx(_by_hand(CYCLE, kw, 10_007), rel=1e-6)  # SB3 sums in float32
    # the evaluation env replays the same episodes: a second evaluation gives the same number
    assert training.passive_eval_return(CYCLE, kw, venv, 2) == got


@pytest.mark.smoke
def test_run_records_passive_return_and_plots_the_learning_curve(tmp_path):
    run = Path(train.main(["--algo", "sac", "--env", CYCLE, "--log-dir", str(tmp_path), "--total-timesteps", "96",
                           "--eval-episodes", "2", "--no-progress", "--hyperparams", "learning_starts=50",
                           "batch_size=16"]))
    cfg = yaml.safe_load((run / "config.yml").read_text())
    assert np.isfinite(cfg["passive_eval_return"]) and np.isfinite(cfg["final_eval_return"])
    assert (run / "learning_curve.png").stat().st_size > 0
    ev = np.load(run / "evaluations.npz")
    assert len(ev["timesteps"]) >= 2  # default eval_freq: a twentieth of the budget


def test_passive_return_of_a_feedforward_run_is_the_passive_damper_s(tmp_path):
    """With feedforward="lookup" the action is a residual on the table, so the run's reference is
    played without the table: the passive damper's return by hand, on the same episodes. (The
    YAML's residual_gain needs a level-scaling table: off here, with the plain table.)"""
    from agents.training.run import TrainingRun

    kw = {"resonance_fraction": 0.5, "warmup": 0.2}
    run = TrainingRun(algo="sac", seed=7, env_id=CYCLE, total_timesteps=64, log_dir=str(tmp_path),
                      env_kwargs={**kw, "feedforward": "lookup", "residual_gain": False}, eval_episodes=2,
                      hyperparams={"learning_starts": 32, "batch_size": 16}, progress=False).setup()
    # the YAML's env_kwargs, merged, without the table and the residual's bounds on it
    plain = {k: v for k, v in run.env_kwargs.items() if k not in ("feedforward", "residual_scale", "residual_gain")}
    expected = _by_hand(CYCLE, plain, 7 + training.EVAL_SEED_OFFSET)
    assert run.config["passive_eval_return"] == pytest.approx(expected, rel=1e-6)
    assert run.config["env_kwargs"]["feedforward"] == "lookup"
