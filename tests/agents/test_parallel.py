"""Seeds and other tasks on Ray (agents.parallel.run_tasks), on an embedded local instance."""

from __future__ import annotations

import json
import os
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

import train  # noqa: E402
from agents import parallel, training  # noqa: E402

TINY = ["--total-timesteps", "300", "--no-progress", "--eval-freq", "10000000", "--checkpoint-freq", "10000000",
        "--n-envs", "1", "--env-kwargs", "warmup=0.05", "--hyperparams", "learning_starts=50", "batch_size=32"]

def test_bad_config_is_refused_before_ray_starts(tmp_path):
    import ray

    # before the module fixture starts Ray
    with pytest.raises(SystemExit, match="hyperparameter batch_size=-1"):
        train.main(["--seeds", "0-1", "--log-dir", str(tmp_path / "logs"), "--hyperparams", "batch_size=-1"])
    assert not ray.is_initialized() and not (tmp_path / "logs").exists()


@pytest.fixture(scope="module")
def ray_local():
    """One embedded Ray instance for the module; run_tasks uses it and leaves it running."""
    ray = pytest.importorskip("ray")
    from ray import cloudpickle

    # the test functions below are not importable on the workers: ship them by value
    cloudpickle.register_pickle_by_value(sys.modules[__name__])
    parallel.init_local(2, log_to_driver=False)
    try:
        yield ray
    finally:
        ray.shutdown()
        cloudpickle.unregister_pickle_by_value(sys.modules[__name__])
    assert not ray.is_initialized()


def niceness():
    return os.nice(0)


def test_embedded_workers_run_at_normal_priority(ray_local):
    # Ray's default worker niceness is 15: a training task would get a sliver of a shared core
    (r,) = parallel.run_tasks(niceness, [{}], verbose=False)
    assert r.status == "ok" and r.value == os.nice(0)


def square_or_fail(x):
    if x == 1:
        raise ValueError(f"injected failure for x={x}")
    return x * x


def fail_seed_1(**kwargs):
    if kwargs["seed"] == 1:
        raise RuntimeError("injected failure of seed 1")
    return training.train_seed_task(**kwargs)


def _params(run):
    from stable_baselines3 import SAC

    sd = SAC.load(Path(run) / "model.zip", device="cpu").policy.state_dict()
    return {k: v.numpy() for k, v in sd.items()}


def test_run_tasks_reports_a_failure_and_keeps_the_others(ray_local):
    results = parallel.run_tasks(square_or_fail, [{"x": 0}, {"x": 1}, {"x": 3}], labels=["a", "b", "c"],
                                 verbose=False)
    assert [r.label for r in results] == ["a", "b", "c"]
    assert [r.status for r in results] == ["ok", "failed", "ok"]
    assert [r.value for r in results] == [0, None, 9]
    assert "Traceback" in results[1].error and "ValueError: injected failure for x=1" in results[1].error
    assert all(r.wall_time_s is not None and r.wall_time_s >= 0 and r.pid for r in results)
    assert results[0].error is None and results[0].to_dict()["status"] == "ok"
    assert ray_local.is_initialized()  # an instance that run_tasks did not start is left running
    assert parallel.run_tasks(square_or_fail, []) == []
    with pytest.raises(ValueError, match="labels has 1 entries for 2 tasks"):
        parallel.run_tasks(square_or_fail, [{"x": 0}, {"x": 2}], labels=["a"])


def test_a_task_raising_eval_error_is_reported_failed_with_its_message(ray_local, tmp_path):
    """evaluate.py's unit of work finds a bad model on a Ray worker: 'failed', not a dead worker."""
    from agents.evaluation import EvalSettings, frequency_grid
    from agents.evaluation.models import run_design

    f, b = frequency_grid(quick=True)
    kw = {"kind": "model", "path": str(tmp_path / "nope.zip"), "name": "x", "freqs": f, "in_band": b,
          "settings": EvalSettings.quick_settings()}
    (r,) = parallel.run_tasks(run_design, [kw], labels=["model:x"], verbose=False)
    assert r.status == "failed" and r.value is None
    assert "EvalError: --models:" in r.error and "nope.zip is not an SB3 model" in r.error
    assert ray_local.is_initialized()


def test_two_seeds_on_ray_write_run_folders_identical_to_in_process_runs(ray_local, tmp_path):
    summary = train.main(["--seeds", "0-1", "--log-dir", str(tmp_path / "ray"), *TINY])
    entries = summary["seeds"]
    assert [e["seed"] for e in entries] == [0, 1] and {e["status"] for e in entries} == {"ok"}
    on_disk = json.loads(Path(summary["path"]).read_text())
    assert Path(summary["path"]).parent == tmp_path / "ray" / "sac"
    assert Path(summary["path"]).name.startswith("seeds_summary_")
    assert on_disk["seeds"] == entries
    for e in entries:
        run = Path(e["run_dir"])
        assert run.parent == tmp_path / "ray" / "sac" and run.name.startswith(
            f"{training.short_env_name(training.default_env_for('sac'))}_seed{e['seed']}_")
        assert (run / "model.zip").is_file() and (run / "monitor.csv").is_file()
        cfg = yaml.safe_load((run / "config.yml").read_text())
        assert cfg["seed"] == e["seed"] and cfg["timesteps_done"] == 300 and e["wall_time_s"] > 0
    # the same seed in-process: bitwise the same policy
    single = train.main(["--seed", "1", "--log-dir", str(tmp_path / "single"), *TINY])
    a, b = _params(entries[1]["run_dir"]), _params(single)
    assert a.keys() == b.keys() and all(np.array_equal(a[k], b[k]) for k in a)
    c = _params(entries[0]["run_dir"])
    assert not all(np.array_equal(a[k], c[k]) for k in a)


def test_a_failing_seed_is_reported_while_the_other_finishes(ray_local, tmp_path, monkeypatch):
    from agents.training import seeds

    monkeypatch.setattr(seeds, "SEED_TASK", fail_seed_1)
    with pytest.raises(SystemExit) as exc:
        train.main(["--seeds", "0", "1", "--log-dir", str(tmp_path), *TINY])
    assert exc.value.code == 1
    (path,) = (tmp_path / "sac").glob("seeds_summary_*.json")
    ok, failed = json.loads(path.read_text())["seeds"]
    assert ok["status"] == "ok" and (Path(ok["run_dir"]) / "model.zip").is_file()
    assert failed["status"] == "failed" and "RuntimeError: injected failure of seed 1" in failed["error"]
    assert failed["run_dir"] is None
