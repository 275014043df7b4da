"""evaluate.py: the same physics for agents and baselines, fail-fast checks, VecNormalize,
the untrained row, and the band peaks recomputed independently from the env's info."""

from __future__ import annotations

import json
import math
import shutil
import subprocess
import sys
import time
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import yaml

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

import evaluate  # noqa: E402
import train  # noqa: E402
from agents.evaluation import models  # noqa: E402
from agents.evaluation.report import iqm_summary  # noqa: E402

FAST = ["--total-timesteps", "300", "--no-progress", "--eval-freq", "100000", "--eval-episodes", "1",
        "--checkpoint-freq", "100000", "--hyperparams", "learning_starts=100", "batch_size=32", "--n-envs", "1"]


def _train(log_dir, seed=0, *extra):
    return Path(train.main(["--algo", "sac", "--seed", str(seed), "--log-dir", str(log_dir), *FAST, *extra]))


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    return _train(tmp_path_factory.mktemp("logs"), 0, "--env", "damper_env/SemiActiveDamper-v0",
                  "--env-kwargs", "excitation_amplitude=60.0")


def _edit_config(run, **changes):
    p = run / "config.yml"
    cfg = yaml.safe_load(p.read_text())
    cfg.update(changes)
    p.write_text(yaml.safe_dump(cfg))


def test_missing_model_fails_within_seconds(tmp_path):
    t = time.time()
    res = subprocess.run([sys.executable, str(ROOT / "evaluate.py"), "--models", str(tmp_path / "nope.zip"),
                          "--out", str(tmp_path / "out")], capture_output=True, text=True, timeout=120)
    assert res.returncode == 1  # the exit code of a user error, as before EvalError became an ordinary exception
    assert res.stderr.strip().startswith("error: --models:") and "nope.zip does not exist" in res.stderr
    assert "Traceback" not in res.stderr
    assert time.time() - t < 60  # the baselines (minutes) never started
    assert not (tmp_path / "out").exists()


def test_eval_error_is_an_ordinary_exception_that_a_task_reports(tmp_path):
    """EvalError is raised inside Ray tasks (a bad model file found by a worker), whose runner
    catches ``Exception``: it must be one, and the task reported 'failed' with its message."""
    from agents import parallel
    from agents.evaluation import EvalSettings, frequency_grid

    assert issubclass(models.EvalError, ValueError) and not issubclass(models.EvalError, SystemExit)
    f, b = frequency_grid(quick=True)
    kw = {"kind": "model", "path": str(tmp_path / "nope.zip"), "name": "x", "freqs": f, "in_band": b,
          "settings": EvalSettings.quick_settings()}
    r = parallel._call(models.run_design, kw, "model:x")
    assert r.status == "failed" and r.value is None
    assert "EvalError: --models:" in r.error and "nope.zip is not an SB3 model" in r.error


def test_corrupt_model_is_refused_before_the_baselines(tmp_path):
    bad = tmp_path / "run" / "model.zip"
    bad.parent.mkdir()
    bad.write_bytes(b"not a zip")
    with pytest.raises(SystemExit, match="not an SB3 model"):
        evaluate.main(["--models", str(bad), "--out", str(tmp_path / "out")])


def test_observation_space_mismatch_is_refused(tmp_path, run_dir):
    run = tmp_path / "priv"
    shutil.copytree(run_dir, run)
    _edit_config(run, env_kwargs={"excitation_amplitude": 60.0, "privileged": True})
    with pytest.raises(SystemExit, match=r"expects observations of shape \(8,\).*\(14,\)"):
        evaluate.main(["--models", str(run), "--out", str(tmp_path / "out")])


def test_model_of_another_algorithm_is_refused_before_the_baselines(tmp_path, run_dir):
    run = tmp_path / "td3"
    shutil.copytree(run_dir, run)
    _edit_config(run, algo="td3")  # a SAC model whose run claims TD3
    with pytest.raises(SystemExit, match=r"does not load as a TD3 model: its policy is 'SACPolicy'"):
        evaluate.main(["--models", str(run), "--out", str(tmp_path / "out")])


def test_corrupt_weights_are_refused_before_the_baselines(tmp_path, run_dir):
    import zipfile

    run = tmp_path / "bad_weights"
    shutil.copytree(run_dir, run)
    src = run_dir / "model.zip"
    with zipfile.ZipFile(src) as zin, zipfile.ZipFile(run / "model.zip", "w") as zout:
        for item in zin.namelist():
            zout.writestr(item, b"not torch" if item == "policy.pth" else zin.read(item))
    with pytest.raises(SystemExit, match=r"does not load as a SAC model"):
        evaluate.main(["--models", str(run), "--out", str(tmp_path / "out")])


def test_models_of_different_physics_are_refused_together(tmp_path, run_dir):
    other = tmp_path / "other"
    shutil.copytree(run_dir, other)
    _edit_config(other, env_kwargs={"physics": {"damper": {"friction_coefficient": 0.6}}})
    with pytest.raises(SystemExit, match="different physics"):
        evaluate.main(["--models", str(run_dir), str(other), "--out", str(tmp_path / "out")])


def test_same_physics_spelled_differently_is_one_physics(run_dir):
    a = models.physics_identity({"damper_mass": 0.2, "resonance_fraction": 0.5})
    assert a == models.physics_identity({})
    assert a != models.physics_identity({"excitation_amplitude": 60.0})


def test_env_kwargs_that_contradict_the_models_are_refused(tmp_path, run_dir):
    with pytest.raises(SystemExit, match="differ from the physics the models were trained in"):
        evaluate.main(["--models", str(run_dir), "--env-kwargs", "excitation_amplitude=90.0",
                       "--out", str(tmp_path / "out")])


def test_interrupted_runs_are_skipped_by_discovery_with_a_note(tmp_path, run_dir):
    logs = tmp_path / "logs"
    shutil.copytree(run_dir, logs / "sac" / "done")
    shutil.copytree(run_dir, logs / "sac" / "stopped")
    _edit_config(logs / "sac" / "stopped", interrupted=True)
    notes = []
    found = models.find_models(logs, report=notes.append)
    assert [p.parent.name for p in found] == ["done"]
    assert any("stopped" in n and "interrupted" in n for n in notes)


def test_untrained_policy_is_the_runs_initial_policy(tmp_path):
    """A run shorter than learning_starts makes no gradient step, so its saved policy is
    its initial one: the untrained row must rebuild exactly that network."""
    import torch

    run = Path(train.main(["--algo", "sac", "--seed", "5", "--log-dir", str(tmp_path), "--total-timesteps", "50",
                           "--no-progress", "--eval-freq", "100000", "--checkpoint-freq", "100000", "--n-envs", "1",
                           "--hyperparams", "learning_starts=1000", "batch_size=32"]))
    saved = models.load_model(run)[0]
    cfg = yaml.safe_load((run / "config.yml").read_text())
    fresh = models.untrained_sac(cfg, 5)
    a, b = saved.policy.state_dict(), fresh.policy.state_dict()
    assert a.keys() == b.keys()
    assert all(torch.equal(a[k], b[k]) for k in a if "actor" in k)
    other = models.untrained_sac(cfg, 6).policy.state_dict()
    assert not all(torch.equal(a[k], other[k]) for k in a if "actor" in k)


def test_vecnormalize_statistics_are_applied(tmp_path):
    from agents.controllers import PolicyController

    run = _train(tmp_path, 1, "--env", "damper_env/SemiActiveDamper-v0", "--hyperparams", "learning_starts=100",
                 "batch_size=32", "normalize=True")
    assert (run / "vecnormalize.pkl").exists()
    model, _, _, norm = models.load_model(run)
    assert norm is not None and not norm.training
    obs = np.random.default_rng(0).normal(size=(4, 8)).astype(np.float32)
    want = model.predict(norm.normalize_obs(obs), deterministic=True)[0].reshape(-1)
    got = PolicyController(model, "x", norm)(obs)
    np.testing.assert_allclose(got, want)
    raw = model.predict(obs, deterministic=True)[0].reshape(-1)
    assert not np.allclose(raw, want)  # the statistics do change the actions


def _band_peak_from_info(env_kwargs, settings, policy_for, with_work=False):
    """Independent recomputation: plain single envs, half peak-to-peak of info['tip_displacement'];
    with ``with_work``, also (actuator work per cycle over the window from info['actuator_work'],
    J, and the frequency) at the band peak."""
    import damper_env  # noqa: F401

    freqs = np.array(settings["frequencies_hz"])[np.array(settings["in_band"])]
    dt = 1e-3
    n = int(round(settings["duration_s"] / dt))
    nw = int(round(settings["window_s"] / dt))
    peaks, works = [], []
    for f in freqs:
        env = gym.make("damper_env/SemiActiveDamper-v0", max_episode_steps=None, **env_kwargs)
        obs, info = env.reset(seed=1, options={"excitation_frequency": float(f)})
        tips = []
        for k in range(n):
            if k == n - nw:
                w0 = info["actuator_work"]
            obs, _, _, _, info = env.step(policy_for(env, obs))
            if k >= n - nw:
                tips.append(info["tip_displacement"])
        tips = np.array(tips)
        peaks.append((0.5 * (tips.max(0) - tips.min(0))).max())
        works.append((info["actuator_work"] - w0) / (settings["window_s"] * f))
    i = int(np.argmax(peaks))
    return (peaks[i], works[i], freqs[i]) if with_work else peaks[i]


def test_summary_band_peaks_recomputed_from_info(tmp_path, run_dir):
    """The acceptance check of the honest-evaluation issue, on the quick grid: the rows
    passive_optimum and synchronous_modulation recomputed from tip_displacement, in the
    agents' physics (excitation_amplitude=60 here), with the full protocol's 3 s runs and
    1 s window (the quick 0.6 s runs are not steady, so they depend on the start phase)."""
    out = tmp_path / "out"
    evaluate.main(["--quick", "--duration", "3", "--window", "1", "--no-plots", "--no-untrained",
                   "--no-scheduled-synchronous",
                   "--models", str(run_dir), "--out", str(out)])
    data = json.loads((out / "summary.json").read_text())
    assert data["env_kwargs"] == {"excitation_amplitude": 60.0}
    rows = {r["name"]: r for r in data["controllers"]}
    st = data["settings"]
    opt = rows["passive_optimum"]
    mass = opt["params"]["damper_mass_kg"]
    peak = _band_peak_from_info({"actuation": "passive", "damper_mass": mass, "excitation_amplitude": 60.0}, st,
                                lambda env, obs: np.zeros(1, np.float32))
    assert peak == pytest.approx(opt["band_peak_tip_amplitude_m"], rel=0.02)
    p = rows["synchronous_modulation"]["params"]

    def sync(env, obs):
        load = p["mean"] + p["amplitude"] * math.cos(math.atan2(obs[5], obs[6]) + p["phase"])
        return np.array([2 * load / env.unwrapped.sim.max_load - 1], np.float32).clip(-1, 1)

    peak, work, f_peak = _band_peak_from_info({"excitation_amplitude": 60.0}, st, sync, with_work=True)
    row = rows["synchronous_modulation"]
    assert peak == pytest.approx(row["band_peak_tip_amplitude_m"], rel=0.02)
    # the energy columns (issue 12): the law's actuator pumps energy, the passive dampers do none
    assert f_peak == pytest.approx(row["peak_frequency_hz"])
    assert work > 0.0
    assert row["actuator_work_per_cycle_at_peak_j"] == pytest.approx(work, rel=0.05)
    assert row["actuator_power_at_peak_w"] == pytest.approx(work * f_peak, rel=0.05)
    assert row["dissipative"] is False
    assert opt["dissipative"] is True and opt["actuator_work_per_cycle_at_peak_j"] == 0.0
    # the agent's row exists, evaluated in its own physics, with its group in "groups"
    # (a 1 ms agent: its group carries the env's suffix, since train.py's default is the per-cycle env)
    assert "sac_1ms_seed0" in rows
    (g,) = [g for g in data["groups"] if g["name"] == "sac_1ms"]
    assert g["n_seeds"] == 1
    assert g["per_seed_vs_passive_optimum_pct"] == [rows["sac_1ms_seed0"]["vs_passive_optimum_pct"]]
    assert g["worst_vs_passive_optimum_pct"] == g["iqm_vs_passive_optimum_pct"]

    assert rows["lyapunov_switching"]["params"]["tuned_in_this_physics"] is False
    # every row names the env it ran in: the 1 ms env here, for the baselines and this agent alike
    assert {r["env_id"] for r in data["controllers"]} == {"damper_env/SemiActiveDamper-v0"}
    assert g["env_id"] == "damper_env/SemiActiveDamper-v0"


def test_iqm_summary_against_hand_values():
    s = iqm_summary([1.0, 2.0, 3.0, 4.0, 100.0, -50.0, 0.0, 5.0])
    # sorted: -50 0 1 2 3 4 5 100; the middle half is 1 2 3 4
    assert s["iqm"] == pytest.approx(2.5)
    assert s["worst"] == 100.0
    lo, hi = s["ci95"]
    assert lo <= 2.5 <= hi


def test_ray_workers_give_the_in_process_results(tmp_path, run_dir):
    """The same designs spread over an embedded Ray instance: identical numbers."""
    pytest.importorskip("ray")
    common = ["--quick", "--no-plots", "--no-untrained", "--models", str(run_dir)]
    a = evaluate.main([*common, "--out", str(tmp_path / "a")])
    b = evaluate.main([*common, "--out", str(tmp_path / "b"), "--workers", "2"])
    ra = {r["name"]: r for r in a["controllers"]}
    rb = {r["name"]: r for r in b["controllers"]}
    assert ra.keys() == rb.keys()
    for k in ra:
        assert ra[k]["band_peak_tip_amplitude_m"] == rb[k]["band_peak_tip_amplitude_m"], k


def test_per_cycle_model_is_evaluated_in_its_own_env(tmp_path):
    run = Path(train.main(["--algo", "sac", "--env", "damper_env/SemiActiveDamperCycle-v0", "--seed", "0",
                           "--log-dir", str(tmp_path), "--total-timesteps", "60", "--no-progress",
                           "--eval-freq", "100000", "--checkpoint-freq", "100000",
                           "--hyperparams", "learning_starts=20", "batch_size=16"]))
    out = tmp_path / "out"
    data = evaluate.main(["--quick", "--no-plots", "--models", str(run), "--out", str(out)])
    rows = {r["name"]: r for r in data["controllers"]}
    agent = [r for n, r in rows.items() if n.endswith("_seed0") and not n.startswith("untrained")]
    cycle, one_ms = "damper_env/SemiActiveDamperCycle-v0", "damper_env/SemiActiveDamper-v0"
    assert len(agent) == 1 and agent[0]["params"]["env_id"] == cycle
    assert any(n.startswith("untrained_sac") for n in rows)
    # summary.json records each agent's own env (the top-level env_id is the baselines')
    assert data["env_id"] == one_ms
    assert agent[0]["env_id"] == cycle
    for name in ("sac", "untrained_sac", "untrained_sac_seed0"):
        assert rows[name]["env_id"] == cycle, name
    for name in ("passive_optimum", "passive_0.20kg", "scheduled_oracle", "synchronous_modulation",
                 "scheduled_synchronous"):
        assert rows[name]["env_id"] == one_ms, name
    assert {g["name"]: g["env_id"] for g in data["groups"]} == {"sac": cycle, "untrained_sac": cycle}
    assert json.loads((out / "summary.json").read_text())["groups"] == data["groups"]
    # the cycle env's evaluation of the run's initial policy equals evaluate_cycle_policy's
    from agents.cycle_eval import evaluate_cycle_policy, sb3_policy
    from agents.evaluation import EvalSettings, frequency_grid

    cfg = yaml.safe_load((run / "config.yml").read_text())
    model = models.untrained_sac(cfg, 0)
    f, b = frequency_grid(quick=True)
    fr = evaluate_cycle_policy(sb3_policy(model), f, b, EvalSettings.quick_settings(),
                               models.agent_kwargs(cfg["env_kwargs"]))
    untrained = [r for n, r in rows.items() if n.startswith("untrained_sac") and n.endswith("seed0")][0]
    assert untrained["band_peak_tip_amplitude_m"] == pytest.approx(fr.band_peak, rel=1e-12)


def test_per_frequency_oracle_takes_the_minimum_at_each_frequency():
    from agents.evaluation import FrequencyResponse, combine_per_frequency

    f = np.array([1.0, 2.0, 3.0])

    def fr(amps, tag):
        n = len(amps)
        return FrequencyResponse(tag, f, np.ones(n, bool), np.array(amps), np.c_[amps, amps], np.array(amps) * 10,
                                 np.zeros((n, 2)), np.zeros((n, 2)), np.zeros(n), np.full(n, float(len(tag))))

    runs = [fr([3.0, 1.0, 5.0], "a"), fr([2.0, 4.0, 6.0], "bb"), fr([9.0, 9.0, 0.5], "ccc")]
    out, best = combine_per_frequency(runs, f, np.ones(3, bool), "oracle", candidates=["A", "B", "C"])
    np.testing.assert_array_equal(out.tip_amplitude, [2.0, 1.0, 0.5])
    np.testing.assert_array_equal(out.root_stress, [20.0, 10.0, 5.0])
    assert out.params["best_params_per_frequency"] == ["B", "A", "C"]
    assert out.band_peak == 2.0


def test_dissipative_mode_rows_absorb_energy(tmp_path):
    """The strictly dissipative mode on the quick grid, no models: every row is marked
    ``dissipative``, the laws are the ones tuned in this mode
    (``agents/tuned_laws_dissipative.json``), and no design's actuator does positive work
    per cycle at its peak beyond 1e-3 of the friction dissipation there (the invariant the
    core enforces). Then the Pareto plot of both modes (smoke: the file is written)."""
    from agents import plots

    out = tmp_path / "diss"
    data = evaluate.main(["--quick", "--no-plots", "--no-scheduled-synchronous", "--env-kwargs",
                          "actuation=dissipative", "--log-dir", str(tmp_path / "none"), "--out", str(out)])
    assert data["env_kwargs"] == {"actuation": "dissipative"}
    rows = {r["name"]: r for r in data["controllers"]}
    for r in rows.values():
        assert r["dissipative"] is True, r["name"]
        assert r["actuator_work_per_cycle_at_peak_j"] <= 1e-3 * r["friction_energy_per_cycle_at_peak_j"], r["name"]
    assert rows["synchronous_modulation"]["params"]["tuned_in_this_physics"] is True
    # the force actuator's quick evaluation, for the second mode of the plot
    data2 = evaluate.main(["--quick", "--no-plots", "--no-scheduled-synchronous", "--log-dir",
                           str(tmp_path / "none"), "--out", str(tmp_path / "force")])
    assert not any(r["dissipative"] for r in data2["controllers"] if r["name"] == "synchronous_modulation")
    path = tmp_path / "pareto.png"
    plots.pareto_plot(path, [("dissipative", data["controllers"]), ("force", data2["controllers"])])
    assert path.stat().st_size > 10_000


def test_pareto_with_an_unreadable_summary_is_refused_first(tmp_path):
    bad = tmp_path / "summary.json"
    bad.write_text("{not json")
    t0 = time.perf_counter()
    with pytest.raises(SystemExit, match=r"^error: --pareto-with .*summary.json: not a readable"):
        evaluate.main(["--quick", "--log-dir", str(tmp_path / "none"), "--out", str(tmp_path / "o"),
                       "--pareto-with", str(bad)])
    assert time.perf_counter() - t0 < 5.0
