"""Training and evaluation scripts: smoke tests plus invariants of their outputs."""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

import evaluate  # noqa: E402
import train  # noqa: E402
from agents import training  # noqa: E402
from agents.evaluation.models import find_models, load_model  # noqa: E402

FAST = ["--total-timesteps", "300", "--no-progress", "--eval-freq", "200", "--eval-episodes", "1",
        "--checkpoint-freq", "200", "--env-kwargs", "warmup=0.05"]
ALGO_FAST = {
    "sac": ["--hyperparams", "learning_starts=100", "batch_size=32"],
    "td3": ["--hyperparams", "learning_starts=100", "batch_size=32"],
    "ppo": ["--n-envs", "2", "--hyperparams", "n_steps=64", "batch_size=32", "n_epochs=2"],
}


def _train(tmp_path, algo, seed=0):
    return train.main(["--algo", algo, "--seed", str(seed), "--log-dir", str(tmp_path), *FAST, *ALGO_FAST[algo]])


@pytest.mark.smoke
@pytest.mark.parametrize("algo", ["sac", "td3", "ppo"])
def test_each_algorithm_trains_300_steps_and_saves(tmp_path, algo):
    run = _train(tmp_path, algo)
    assert (run / "model.zip").is_file()
    cfg = yaml.safe_load((run / "config.yml").read_text())
    assert cfg["algo"] == algo and cfg["seed"] == 0 and cfg["timesteps_done"] >= 300
    # the YAML's env_kwargs, with --env-kwargs on top (merged: rl-zoo's --env-kwargs replaces them)
    yml = yaml.safe_load((ROOT / "agents" / "hyperparams" / f"{algo}.yml").read_text())
    env_id = training.default_env_for(algo)
    assert cfg["env_id"] == env_id
    assert cfg["env_kwargs"] == {**yml[env_id].get("env_kwargs", {}), "warmup": 0.05}
    assert any((run / "checkpoints").glob("*.zip"))
    assert any((run / "tb").rglob("events.out.tfevents*"))
    model, found_algo, _, norm = load_model(run)
    assert norm is None  # no VecNormalize in this config
    assert found_algo == algo
    n_obs, n_act = model.observation_space.shape[0], model.action_space.shape[0]
    act, _ = model.predict(np.zeros((3, n_obs), np.float32), deterministic=True)
    assert act.shape == (3, n_act) and np.all(np.abs(act) <= 1.0)


@pytest.mark.smoke
def test_env_kwargs_flag_overrides_the_yaml(tmp_path):
    run = train.main(["--algo", "sac", "--log-dir", str(tmp_path), *FAST, "resonance_fraction=0.2",
                      *ALGO_FAST["sac"]])
    cfg = yaml.safe_load((run / "config.yml").read_text())
    assert cfg["env_kwargs"]["resonance_fraction"] == 0.2
    assert cfg["env_kwargs"]["warmup"] == 0.05


def test_seeded_run_is_reproducible(tmp_path):
    import torch

    a = load_model(_train(tmp_path / "a", "sac", seed=3))[0]
    b = load_model(_train(tmp_path / "b", "sac", seed=3))[0]
    c = load_model(_train(tmp_path / "c", "sac", seed=4))[0]
    pa, pb, pc = (dict(m.policy.state_dict()) for m in (a, b, c))
    assert all(torch.equal(pa[k], pb[k]) for k in pa)
    assert not all(torch.equal(pa[k], pc[k]) for k in pa)


def test_bad_flags_are_rejected(tmp_path):
    with pytest.raises(SystemExit, match="unknown hyperparameter 'nope'"):
        train.main(["--algo", "sac", "--log-dir", str(tmp_path), "--hyperparams", "nope=1"])
    with pytest.raises(SystemExit, match="damper_mass"):
        train.main(["--algo", "sac", "--log-dir", str(tmp_path), "--env-kwargs", "damper_mass=-1"])
    with pytest.raises(SystemExit, match="key=value"):
        train.main(["--algo", "sac", "--log-dir", str(tmp_path), "--env-kwargs", "damper_mass"])


def test_evaluate_quick_on_a_trained_model(tmp_path):
    run = _train(tmp_path / "logs", "sac")
    out = tmp_path / "results"
    summary = evaluate.main(["--quick", "--models", str(run / "model.zip"), "--out", str(out)])
    data = json.loads((out / "summary.json").read_text())
    assert data == json.loads(json.dumps(summary, default=float))
    rows = {r["name"]: r for r in data["controllers"]}
    for key in ("passive_optimum", "scheduled_oracle", "lyapunov_switching", "homogeneous_friction",
                "synchronous_modulation", "sac_seed0", "sac"):
        assert key in rows
    opt = rows["passive_optimum"]
    passive = [r for n, r in rows.items() if n.startswith("passive_") and n != "passive_optimum"]
    # the optimum is the lowest band peak of the sweep, and the percentages are relative to it
    assert opt["band_peak_tip_amplitude_m"] == min(r["band_peak_tip_amplitude_m"] for r in passive)
    assert opt["vs_passive_optimum_pct"] == 0.0
    for r in data["controllers"]:
        expect = 100.0 * (r["band_peak_tip_amplitude_m"] / opt["band_peak_tip_amplitude_m"] - 1.0)
        assert math.isclose(r["vs_passive_optimum_pct"], expect, rel_tol=1e-12, abs_tol=1e-12)
        assert 0.0 < r["band_peak_tip_amplitude_m"] < 0.05
    for name in ("summary.csv", "frequency_response.csv", "frequency_response.png", "band_peaks.png",
                 "time_histories.png", "hysteresis.png", "seed_figs16-19.png", "seed_figs20-21.png"):
        assert (out / name).stat().st_size > 0, name


@pytest.mark.slow
def test_rl_zoo_trains_the_per_cycle_env(tmp_path):
    """rl-zoo on the per-cycle env (the env that learns; README, Results) with the section of
    agents/hyperparams/sac.yml for it, env_kwargs included. No --env-kwargs here: the zoo's
    flag replaces the YAML's env_kwargs (resonance_fraction, stress_weight) instead of adding
    to them, as train.py's does."""
    pytest.importorskip("rl_zoo3")
    import subprocess

    import gymnasium as gym
    from stable_baselines3 import SAC

    import damper_env

    yml = yaml.safe_load((ROOT / "agents/hyperparams/sac.yml").read_text())[damper_env.CYCLE_ENV_ID]
    if yml["policy"] not in SAC.policy_aliases:
        pytest.xfail(f"the YAML's policy {yml['policy']!r} is this project's (agents/), which the zoo cannot resolve")
    cmd = [sys.executable, "-m", "rl_zoo3.train", "--algo", "sac", "--env", damper_env.CYCLE_ENV_ID,
           "--gym-packages", "damper_env", "-n", "100", "--conf-file", str(ROOT / "agents/hyperparams/sac.yml"),
           "--hyperparams", "learning_starts:50", "batch_size:32", "-f", str(tmp_path), "--eval-freq", "-1"]
    res = subprocess.run(cmd, cwd=tmp_path, capture_output=True, text=True, timeout=600)
    assert res.returncode == 0, res.stderr[-2000:]
    assert f"env_kwargs={yml['env_kwargs']}" in res.stdout  # the YAML's, stress_weight=1.0 included
    (model,) = tmp_path.rglob("*SemiActiveDamperCycle-v0.zip")
    env = gym.make(damper_env.CYCLE_ENV_ID)
    assert SAC.load(model, device="cpu").observation_space.shape == env.observation_space.shape


def test_find_models_takes_the_newest_batch_of_one_config(tmp_path):
    # runs of the same effective config (env_kwargs from the YAML or from --env-kwargs) form
    # one batch; an older run of another config and an older duplicate seed are left out
    import os

    def run(name, seed, env_kwargs, hp, mtime):
        d = tmp_path / "sac" / name
        (d / "best_model").mkdir(parents=True)
        cfg = {"algo": "sac", "seed": seed, "total_timesteps": 10, "n_envs": 1, "env_kwargs": env_kwargs,
               "hyperparams": hp, "timesteps_done": 10, "interrupted": False}
        (d / "config.yml").write_text(yaml.safe_dump(cfg))
        for f in (d / "model.zip", d / "best_model" / "best_model.zip"):
            f.write_bytes(b"")
        os.utime(d / "model.zip", (mtime, mtime))
        return d

    hp = {"gamma": 0.99}
    run("old_other", 0, {}, hp, 1.0)
    run("a_cli", 0, {"resonance_fraction": 0.5}, hp, 2.0)
    run("b_cli", 1, {"resonance_fraction": 0.5}, hp, 3.0)
    run("c_yaml", 1, {"resonance_fraction": 0.5}, {**hp, "env_kwargs": {"resonance_fraction": 0.5}}, 4.0)
    found = find_models(tmp_path)
    names = sorted({p.parent.name if p.name == "model.zip" else p.parent.parent.name for p in found})
    assert names == ["a_cli", "c_yaml"]  # seed 1: the later run wins
    assert len(found) == 4  # each with its best checkpoint
