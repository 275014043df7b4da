"""train.py's command line: refused inputs, Ctrl-C and crashes, config.yml, the env flag, packaging."""

from __future__ import annotations

import signal
import subprocess
import sys
import time
import zipfile
from pathlib import Path

import numpy as np
import pytest
import yaml

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

import damper_env  # noqa: E402
import train  # noqa: E402
from agents import training  # noqa: E402

TINY = ["--total-timesteps", "300", "--no-progress", "--eval-freq", "10000000", "--checkpoint-freq", "10000000",
        "--n-envs", "1", "--env-kwargs", "warmup=0.05", "--hyperparams", "learning_starts=50", "batch_size=32"]


def _refused(capsys, argv, *needles):
    """argparse refusal: exit code 2, stderr names the flag, the value and what is allowed."""
    with pytest.raises(SystemExit) as exc:
        train.main(argv)
    assert exc.value.code == 2
    err = capsys.readouterr().err
    for needle in needles:
        assert needle in err, (needle, err)


@pytest.mark.parametrize("flag, value, allowed", [
    ("--n-envs", "0", "an integer >= 1"),
    ("--n-envs", "-3", "an integer >= 1"),
    ("--seed", "-1", f"an integer in [0, {training.MAX_SEED}]"),
    ("--seed", str(2**32), f"an integer in [0, {training.MAX_SEED}]"),
    ("--seed", "x", "an integer in [0,"),
    ("--total-timesteps", "0", "an integer >= 1"),
    ("--eval-freq", "0", "an integer >= 1"),
    ("--eval-episodes", "0", "an integer >= 1"),
    ("--checkpoint-freq", "-5", "an integer >= 1"),
    ("--threads", "0", "an integer >= 1"),
    ("--cpus-per-seed", "0", "a number > 0"),
    ("--seeds", "3-1", "a range A-B of them with A <= B"),
    ("--seeds", "-1", "a seed in [0,"),
])
def test_out_of_range_flags_are_refused_before_any_run_folder(tmp_path, capsys, flag, value, allowed):
    logs = tmp_path / "logs"
    _refused(capsys, ["--log-dir", str(logs), flag, value], f"argument {flag}", value, allowed)
    assert not logs.exists()


def test_seed_and_seeds_are_mutually_exclusive_and_seeds_unique(tmp_path, capsys):
    _refused(capsys, ["--log-dir", str(tmp_path), "--seed", "1", "--seeds", "0-2"], "not allowed with argument")
    _refused(capsys, ["--log-dir", str(tmp_path), "--seeds", "0-2", "2"], "seed 2 is given more than once")
    _refused(capsys, ["--log-dir", str(tmp_path), "--ray-address", "auto"], "--ray-address goes with --seeds")
    _refused(capsys, ["--log-dir", str(tmp_path), "--env", "damper_env/Nope-v0"], "argument --env",
             "invalid choice")
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("algo, hp, pattern", [
    ("sac", "learning_rate=abc", r"hyperparameter learning_rate='abc' is not allowed for sac: it must be a number > 0"),
    ("sac", "learning_rate=lin_x", r"learning_rate='lin_x'.*'lin_<number > 0>'"),
    ("sac", "batch_size=-1", r"hyperparameter batch_size=-1 .* an integer >= 1"),
    ("sac", "batch_size=2.5", r"batch_size=2.5 .* an integer >= 1"),
    ("sac", "gamma=1.5", r"gamma=1.5 .* a number in \(0, 1\]"),
    ("sac", "gamma=0", r"gamma=0 .* a number in \(0, 1\]"),
    ("sac", "tau=0", r"tau=0 .* a number in \(0, 1\]"),
    ("sac", "buffer_size=0", r"buffer_size=0 .* an integer >= 1"),
    ("sac", "learning_starts=-1", r"learning_starts=-1 .* an integer >= 0"),
    ("sac", "train_freq=0", r"train_freq=0 .* an integer >= 1"),
    ("sac", "gradient_steps=0", r"gradient_steps=0 .* an integer >= 1, or -1"),
    ("sac", "ent_coef=bad", r"ent_coef='bad' .* 'auto', 'auto_<number > 0>' or a number >= 0"),
    ("sac", "ent_coef=auto_-1", r"ent_coef='auto_-1'"),
    ("sac", "use_sde=1", r"use_sde=1 .* true or false"),
    ("sac", "policy_kwargs=dict(net_arch=", r"policy_kwargs=.* does not evaluate"),
    ("sac", "target_entropy=low", r"target_entropy='low' .* 'auto' or a number"),
    ("td3", "policy_delay=0", r"policy_delay=0 .* an integer >= 1"),
    ("ppo", "n_steps=0", r"n_steps=0 .* an integer >= 1"),
    ("ppo", "batch_size=1", r"batch_size=1 .* an integer >= 2"),
    ("ppo", "clip_range=-0.2", r"clip_range=-0.2 .* a number > 0"),
    ("ppo", "gae_lambda=2", r"gae_lambda=2 .* a number in \[0, 1\]"),
    ("ppo", "ent_coef=auto", r"ent_coef='auto' is not allowed for ppo: it must be a number >= 0"),
])
def test_bad_hyperparameters_are_refused_before_any_run_folder(tmp_path, algo, hp, pattern):
    logs = tmp_path / "logs"
    with pytest.raises(SystemExit, match=pattern) as exc:
        train.main(["--algo", algo, "--log-dir", str(logs), "--hyperparams", hp])
    assert "\n" not in str(exc.value.code)
    assert not logs.exists()


def test_what_only_sb3_checks_is_refused_in_one_line_before_any_run_folder(tmp_path):
    # PPO asserts n_steps * n_envs > 1 in its constructor: the model is built on the real env first
    logs = tmp_path / "logs"
    with pytest.raises(SystemExit, match=r"SB3 refused the ppo hyperparameters: AssertionError") as exc:
        train.main(["--algo", "ppo", "--log-dir", str(logs), "--n-envs", "1", "--hyperparams", "n_steps=1"])
    assert "\n" not in str(exc.value.code)
    assert not logs.exists()


def test_bad_env_kwargs_leave_no_run_folder(tmp_path):
    logs = tmp_path / "logs"
    with pytest.raises(SystemExit, match="damper_mass"):
        train.main(["--log-dir", str(logs), "--env-kwargs", "damper_mass=-1"])
    with pytest.raises(SystemExit, match="ambiguous: write true or false"):
        train.main(["--log-dir", str(logs), "--env-kwargs", "privileged=yes"])
    assert not logs.exists() or not any(logs.rglob("*"))


def test_log_dir_that_is_a_file_is_a_clear_error(tmp_path):
    f = tmp_path / "afile"
    f.write_text("x")
    with pytest.raises(SystemExit, match=r"--log-dir '.*afile': '.*afile' exists and is not a directory"):
        train.main(["--log-dir", str(f)])
    (tmp_path / "logs").mkdir()
    (tmp_path / "logs" / "sac").write_text("x")
    with pytest.raises(SystemExit, match=r"logs/sac' exists and is not a directory"):
        train.main(["--log-dir", str(tmp_path / "logs")])


def test_parse_kv_reads_yaml_booleans_and_refuses_ambiguous_ones():
    got = training.parse_kv(["a=false", "b=TRUE", "c=False", "d='false'", "e=1e-3", "f=abc", "g=[1, 2]"], "--x")
    assert got == {"a": False, "b": True, "c": False, "d": "false", "e": 1e-3, "f": "abc", "g": [1, 2]}
    assert got["a"] is False and got["b"] is True
    for bad in ("yes", "No", "on", "OFF"):
        with pytest.raises(training.ConfigError, match=rf"--env-kwargs privileged='{bad}' is ambiguous"):
            training.parse_kv([f"privileged={bad}"], "--env-kwargs")
    with pytest.raises(training.ConfigError, match="must look like key=value"):
        training.parse_kv(["novalue"], "--hyperparams")
    with pytest.raises(training.ConfigError, match="empty key"):
        training.parse_kv(["=3"], "--hyperparams")


def test_help_shows_every_default_and_the_ray_flags(capsys):
    with pytest.raises(SystemExit) as exc:
        train.main(["--help"])
    assert exc.value.code == 0
    out = capsys.readouterr().out
    for needle in ("--seeds", "--ray-address", "--cpus-per-seed", "--env", "(default: 8)", "(default: logs)",
                   "damper_env/SemiActiveDamperCycle-v0"):
        assert needle in out, needle
    for action in train.build_parser()._actions:
        assert action.help, action.option_strings


def test_conf_file_gives_the_earlier_envelope_default_as_its_models_recorded_it():
    # agents/hyperparams/sac_envelope_asymmetric.yml is the per-cycle entry of sac.yml before the
    # identifying table: its hyperparameters are those the committed models of that run recorded
    rec = yaml.safe_load((ROOT / "docs/results/models_envelope/sac_seed0/config.yml").read_text())
    conf = ROOT / "agents/hyperparams/sac_envelope_asymmetric.yml"
    assert training.load_hyperparams("sac", {}, conf_file=conf) == rec["hyperparams"]
    assert training.default_env_for("sac", conf) == training.DEFAULT_ENV_ID
    # and the default YAML is another configuration (the identifying table's residual)
    from damper_env.envs.feedforward import LIBRARIES

    assert training.load_hyperparams("sac", {})["env_kwargs"]["feedforward"] in LIBRARIES


def test_conf_file_gives_the_session_36_default_as_its_models_recorded_it():
    # agents/hyperparams/sac_identify.yml is the per-cycle entry of sac.yml before the library gained
    # its soft-contact tables and the residual its gain: the hyperparameters its models recorded
    rec = yaml.safe_load((ROOT / "docs/results/models_envelope_identify/sac_seed0/config.yml").read_text())
    conf = ROOT / "agents/hyperparams/sac_identify.yml"
    assert training.load_hyperparams("sac", {}, conf_file=conf) == rec["hyperparams"]
    # today's default differs from it in the table's library and the residual's gain only
    now = training.load_hyperparams("sac", {})
    assert {k: v for k, v in now["env_kwargs"].items() if k not in ("feedforward", "residual_gain")} == {
        k: v for k, v in rec["hyperparams"]["env_kwargs"].items() if k != "feedforward"}
    assert {k: v for k, v in now.items() if k != "env_kwargs"} == {
        k: v for k, v in rec["hyperparams"].items() if k != "env_kwargs"}
    assert now["env_kwargs"]["residual_gain"] is True


def test_the_committed_default_models_are_the_default_yaml():
    # the README's default figures come from docs/results/models_envelope_identify_low_mu: every
    # seed recorded the hyperparameters that `python train.py --algo sac` loads today
    now = training.load_hyperparams("sac", {})
    cfgs = sorted((ROOT / "docs/results/models_envelope_identify_low_mu").glob("sac_seed*/config.yml"))
    assert len(cfgs) == 10
    for cfg in cfgs:
        assert yaml.safe_load(cfg.read_text())["hyperparams"] == now, cfg


def test_conf_file_gives_the_session_38_default_as_its_models_recorded_it():
    # agents/hyperparams/sac_identify_dense.yml is the per-cycle entry of sac.yml before the library
    # gained its mu 0.25 tables: every seed of docs/results/models_envelope_identify_dense recorded
    # it, and today's default differs from it in the library only
    conf = training.load_hyperparams("sac", {}, conf_file=ROOT / "agents/hyperparams/sac_identify_dense.yml")
    cfgs = sorted((ROOT / "docs/results/models_envelope_identify_dense").glob("sac_seed*/config.yml"))
    assert len(cfgs) == 10
    for cfg in cfgs:
        assert yaml.safe_load(cfg.read_text())["hyperparams"] == conf, cfg
    now = training.load_hyperparams("sac", {})
    assert (conf["env_kwargs"]["feedforward"], now["env_kwargs"]["feedforward"]) == (
        "identify_lookup_dense", "identify_lookup_low_mu")
    assert {**now, "env_kwargs": {**now["env_kwargs"], "feedforward": None}} == {
        **conf, "env_kwargs": {**conf["env_kwargs"], "feedforward": None}}


def _first_half_configs(half: str, full: str) -> list:
    """The 10 seeds' config.yml of the 15k models in ``half``, after checking that each seed's
    evaluations are those of its 30k run in ``full`` at every shared timestep, bit for bit (with a
    constant learning rate a run is the same up to any decision)."""
    half, full = ROOT / half, ROOT / full
    cfgs = sorted(half.glob("sac_seed*/config.yml"))
    assert len(cfgs) == 10
    for cfg in cfgs:
        a, b = (np.load(d / cfg.parent.name / "evaluations.npz") for d in (half, full))
        shared = np.intersect1d(a["timesteps"], b["timesteps"])
        assert len(shared) == 10 and shared[-1] == 15000
        ia, ib = (np.searchsorted(x["timesteps"], shared) for x in (a, b))
        assert np.array_equal(a["results"][ia], b["results"][ib]), cfg
    return [yaml.safe_load(cfg.read_text()) for cfg in cfgs]


def test_the_15k_attempt_is_the_default_stopped_at_half_its_run():
    # issue 20's attempt (README, Performance: Training): docs/results/models_envelope_identify_dense_15k
    # recorded the session-38 default's hyperparameters but n_timesteps
    now = training.load_hyperparams("sac", {}, conf_file=ROOT / "agents/hyperparams/sac_identify_dense.yml")
    assert isinstance(now["learning_rate"], float)
    for rec in _first_half_configs("docs/results/models_envelope_identify_dense_15k",
                                   "docs/results/models_envelope_identify_dense"):
        hp = rec["hyperparams"]
        assert hp["n_timesteps"] == 15000 and {**hp, "n_timesteps": now["n_timesteps"]} == now


def test_the_15k_attempt_on_todays_default_is_its_first_half():
    # the same attempt on today's default (python train.py --algo sac --total-timesteps 15000):
    # docs/results/models_envelope_identify_low_mu_15k recorded today's hyperparameters and a budget of 15k
    now = training.load_hyperparams("sac", {})
    for rec in _first_half_configs("docs/results/models_envelope_identify_low_mu_15k",
                                   "docs/results/models_envelope_identify_low_mu"):
        assert rec["hyperparams"] == now and rec["total_timesteps"] == 15000


def test_conf_file_gives_the_session_37_default_as_its_models_recorded_it():
    # agents/hyperparams/sac_identify_mu_k.yml is the per-cycle entry of sac.yml before the library
    # gained its stiff tables (identify_lookup_dense): the hyperparameters its models recorded
    rec = yaml.safe_load((ROOT / "docs/results/models_envelope_identify_mu_k/sac_seed0/config.yml").read_text())
    conf = ROOT / "agents/hyperparams/sac_identify_mu_k.yml"
    assert training.load_hyperparams("sac", {}, conf_file=conf) == rec["hyperparams"]
    now = training.load_hyperparams("sac", {})
    assert now["env_kwargs"]["feedforward"] != rec["hyperparams"]["env_kwargs"]["feedforward"]
    assert {**now, "env_kwargs": {**now["env_kwargs"], "feedforward": None}} == {
        **rec["hyperparams"], "env_kwargs": {**rec["hyperparams"]["env_kwargs"], "feedforward": None}}


def test_a_bad_conf_file_is_refused_before_any_run_folder(tmp_path):
    logs = tmp_path / "logs"
    with pytest.raises(SystemExit, match=r"--conf-file '.*nope\.yml' is not a file"):
        train.main(["--log-dir", str(logs), "--conf-file", str(tmp_path / "nope.yml")])
    bad = tmp_path / "bad.yml"
    bad.write_text("- a list, not a mapping\n")
    with pytest.raises(SystemExit, match=r"bad\.yml must map env ids to hyperparameters, got list"):
        train.main(["--log-dir", str(logs), "--conf-file", str(bad)])
    other = tmp_path / "other.yml"
    other.write_text("Pendulum-v1:\n  n_timesteps: 10\n")
    with pytest.raises(SystemExit, match=r"other\.yml has no entry for damper_env/SemiActiveDamper-v0"):
        train.main(["--log-dir", str(logs), "--conf-file", str(other)])
    assert not logs.exists()


def test_env_ids_and_the_default_env():
    assert training.DEFAULT_ENV_ID == "damper_env/SemiActiveDamperCycle-v0"
    assert training.DEFAULT_ENV_ID in training.env_ids()
    # SAC has hyperparameters for the per-cycle env; TD3 and PPO fall back to the 1 ms env
    assert training.default_env_for("sac") == training.DEFAULT_ENV_ID
    assert training.default_env_for("td3") == training.default_env_for("ppo") == damper_env.ENV_ID
    assert training.env_ids() == tuple(getattr(damper_env, "ENV_IDS", (damper_env.ENV_ID,)))
    assert training.short_env_name(damper_env.ENV_ID) == "SemiActiveDamper-v0"


def test_make_envs_uses_make_vec_env_with_a_monitor_for_other_env_ids(tmp_path):
    from stable_baselines3.common.vec_env import DummyVecEnv

    from damper_env.envs.vector import SB3VecEnv

    venv, monitor = training.make_envs(2, 0, {}, "native", env_id="Pendulum-v1")
    assert isinstance(venv, DummyVecEnv)
    venv = monitor(venv, filename=str(tmp_path / "monitor.csv"))
    venv.reset()
    for _ in range(201):  # Pendulum-v1 truncates at 200 steps
        venv.step(np.zeros((2, 1), np.float32))
    venv.close()
    lines = (tmp_path / "monitor.csv").read_text().splitlines()
    assert len(lines) >= 4  # the header lines, then one row per finished episode
    native, _ = training.make_envs(1, 0, {"warmup": 0.05}, "native", env_id=damper_env.ENV_ID)
    assert isinstance(native, SB3VecEnv)


def test_untrained_model_builder_matches_the_start_of_a_run(tmp_path):
    # no gradient step before learning_starts: the saved policy is the one the run started from
    from stable_baselines3 import SAC

    run = train.main(["--seed", "5", "--log-dir", str(tmp_path), *TINY, "learning_starts=1000"])
    hp = training.load_hyperparams("sac", {"learning_starts": 1000, "batch_size": 32})
    # the run's env arguments: the YAML's (observe_context sets the observation's size) and TINY's
    venv, _ = training.make_envs(1, 5, {**hp["env_kwargs"], "warmup": 0.05}, "native")
    fresh = training.build_model("sac", venv, 5, hp).policy.state_dict()
    saved = SAC.load(run / "model.zip", device="cpu").policy.state_dict()
    assert fresh.keys() == saved.keys()
    assert all(np.array_equal(fresh[k].numpy(), saved[k].numpy()) for k in fresh)
    other = training.build_model("sac", venv, 6, hp).policy.state_dict()
    assert not all(np.array_equal(fresh[k].numpy(), other[k].numpy()) for k in fresh)


@pytest.mark.smoke
def test_config_records_command_git_and_versions(tmp_path):
    argv = ["--log-dir", str(tmp_path), "--env", damper_env.ENV_ID, *TINY, "--env-kwargs", "warmup=0.05",
            "privileged=false"]
    run = train.main(argv)
    cfg = yaml.safe_load((run / "config.yml").read_text())
    assert run.name.startswith("SemiActiveDamper-v0_seed0_")
    assert cfg["command"][1:] == argv
    assert cfg["env_kwargs"]["privileged"] is False  # a bool, not the string 'false'
    for name in ("damper_env", "stable_baselines3", "torch", "python", "gymnasium", "numpy", "scipy", "numba"):
        assert cfg["versions"][name], name
    git = cfg["git"]
    if git is not None:  # None outside a git checkout
        assert len(git["commit"]) == 40 and isinstance(git["dirty"], bool)
    assert cfg["interrupted"] is False and cfg["timesteps_done"] == 300
    assert training.git_state(tmp_path) is None


def test_a_crash_during_training_saves_the_model_and_re_raises(tmp_path, monkeypatch):
    from stable_baselines3 import SAC

    def boom(self, *args, **kwargs):
        raise RuntimeError("injected crash in SAC.train")

    monkeypatch.setattr(SAC, "train", boom)
    with pytest.raises(RuntimeError, match="injected crash") as exc:
        train.main(["--log-dir", str(tmp_path), *TINY])
    run = Path(exc.value.task_result)
    assert (run / "model.zip").is_file()
    cfg = yaml.safe_load((run / "config.yml").read_text())
    assert "injected crash" in cfg["error"] and cfg["interrupted"] is False
    assert 50 <= cfg["timesteps_done"] < 300


def test_ctrl_c_saves_the_model_and_exits_130(tmp_path):
    logs = tmp_path / "logs"
    cmd = [sys.executable, str(ROOT / "train.py"), "--log-dir", str(logs), *TINY]
    cmd[cmd.index("300")] = "10000000"  # would run for hours
    proc = subprocess.Popen(cmd, cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.time() + 120
        while not list(logs.glob("sac/*/config.yml")):
            assert proc.poll() is None, proc.communicate()
            assert time.time() < deadline, "no config.yml within 120 s"
            time.sleep(0.1)
        proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 130, err[-2000:]
    (run,) = logs.glob("sac/*")
    assert (run / "model.zip").is_file()
    assert yaml.safe_load((run / "config.yml").read_text())["interrupted"] is True
    assert "interrupted: saving the model" in out


@pytest.mark.slow
def test_wheel_contains_package_data_and_license(tmp_path):
    import shutil

    src = tmp_path / "src"
    ignore = shutil.ignore_patterns("__pycache__", "*.pyc", "*.egg-info")
    src.mkdir()
    for name in ("pyproject.toml", "README.md", "LICENSE"):
        shutil.copy2(ROOT / name, src / name)
    for pkg in ("damper_env", "agents"):
        shutil.copytree(ROOT / pkg, src / pkg, ignore=ignore)
    res = subprocess.run([sys.executable, "-m", "pip", "wheel", str(src), "--no-deps", "-q", "-w", str(tmp_path / "w")],
                         capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stderr[-2000:]
    (whl,) = (tmp_path / "w").glob("damper_env-*.whl")
    names = zipfile.ZipFile(whl).namelist()
    assert "agents/tuned_laws.json" in names
    for algo in training.ALGOS:
        assert f"agents/hyperparams/{algo}.yml" in names
    assert any(n.endswith("dist-info/licenses/LICENSE") or n.endswith("dist-info/LICENSE") for n in names)
    meta = zipfile.ZipFile(whl).read(next(n for n in names if n.endswith("dist-info/METADATA"))).decode()
    requires = [line for line in meta.splitlines() if line.startswith("Requires-Dist:")]
    assert not any("stable-baselines3[extra]" in r for r in requires)
    for dep in ("stable-baselines3", "tensorboard", "tqdm", "rich", "ray==2.58.0", "torch==2.13.0"):
        assert any(r.replace(" ", "").startswith(f"Requires-Dist:{dep}") for r in requires), dep
    assert any("requests" in r and 'extra == "zoo"' in r for r in requires)
    assert any(r.replace(" ", "").startswith("Requires-Dist:sb3-contrib==2.9.0") and 'extra == "contrib"' in r
               for r in requires)


def test_license_is_mit():
    text = (ROOT / "LICENSE").read_text()
    assert text.startswith("MIT License") and "Copyright (c) 2026 the damper_env developers" in text


@pytest.mark.smoke
def test_a_single_seed_runs_in_process_without_ray(tmp_path):
    code = ("import sys, train; run = train.main(sys.argv[1:]); "
            "assert 'ray' not in sys.modules, 'ray was imported'; print(run)")
    res = subprocess.run([sys.executable, "-c", code, "--log-dir", str(tmp_path), *TINY], cwd=ROOT,
                         capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stderr[-2000:]
    assert (Path(res.stdout.strip().splitlines()[-1]) / "model.zip").is_file()


def test_callback_frequencies_come_from_the_budget_that_runs(tmp_path):
    """``train.py --algo ppo --total-timesteps 300``: PPO runs one rollout of 8 envs x 1000
    steps, and the default evaluation and checkpoint frequencies come from those 8000 steps
    (20 evaluations and 10 checkpoints, at most one per rollout: the policy changes only
    between PPO's rollouts), not from the 300 requested (every 15 steps: every vector step)."""
    import shutil

    run = training.TrainingRun(algo="ppo", env_id=training.default_env_for("ppo"), total_timesteps=300,
                               log_dir=str(tmp_path), eval_episodes=1, progress=False, command=["test"]).setup()
    try:
        assert (run.n_envs, run.model.n_steps) == (8, 1000)
        assert run.budget == 8000
        assert (run.eval_freq, run.checkpoint_freq) == (8000, 8000)
        checkpoint, evaluation, _ = run.callbacks.callbacks
        assert (evaluation.eval_freq, checkpoint.save_freq) == (1000, 1000)  # vector steps: once per rollout
        assert (run.config["timesteps_planned"], run.config["eval_freq"]) == (8000, 8000)
    finally:
        run.venv.close()
        run.eval_env.close()
        shutil.rmtree(run.run_dir)
    # explicit frequencies are kept; many rollouts give 20 evaluations, on whole rollouts
    assert training.callback_frequencies(8000, 8000, eval_freq=15, checkpoint_freq=7) == (15, 7)
    assert training.callback_frequencies(800_000, 8000) == (40_000, 80_000)
    assert training.callback_frequencies(81_000, 8000) == (8000, 16_000)


def test_off_policy_budget_rounds_up_to_whole_vector_steps():
    hp = training.load_hyperparams("sac", {"learning_starts": 10}, env_id=damper_env.ENV_ID)
    venv, _ = training.make_envs(4, 0, {"warmup": 0.05}, "native", env_id=damper_env.ENV_ID)
    model = training.build_model("sac", venv, 0, hp)
    assert training.rollout_size(model) == 4
    assert training.budget_that_runs(model, 301) == 304
    assert training.budget_that_runs(model, 400_000) == 400_000
    model = training.build_model("sac", venv, 0, {**hp, "train_freq": (3, "step")})
    assert training.budget_that_runs(model, 301) == 312
    venv.close()


def _train_and_load(tmp_path, algo):
    """A tiny train.py run of ``algo`` on the default env, read back by evaluate.py's loader."""
    from agents.evaluation.models import load_model

    run = train.main(["--algo", algo, "--seed", "1", "--log-dir", str(tmp_path), *TINY, "learning_starts=100",
                      "batch_size=32"])
    cfg = yaml.safe_load((run / "config.yml").read_text())
    assert cfg["algo"] == algo and cfg["env_id"] == training.DEFAULT_ENV_ID
    model, loaded, _, _ = load_model(run / "model.zip", cfg)
    assert loaded == algo
    return model


@pytest.mark.parametrize("algo", ["crossq", "tqc"])
def test_contrib_algos_without_sb3_contrib_are_refused_with_the_install_command(monkeypatch, tmp_path, algo):
    monkeypatch.setitem(sys.modules, "sb3_contrib", None)  # import sb3_contrib raises ImportError
    with pytest.raises(training.ConfigError, match=rf"algo '{algo}' needs sb3-contrib.*pip install -e \"\.\[contrib\]\""):
        training.algo_class(algo)
    with pytest.raises(SystemExit, match=f"error: algo '{algo}' needs sb3-contrib"):
        train.main(["--algo", algo, "--log-dir", str(tmp_path), *TINY])
    assert not (tmp_path / algo).exists()


def test_tqc_takes_its_yaml_and_saves_a_tqc_model(tmp_path):
    """tqc.yml's settings reach the model (2 critics of 25 quantiles, 2 dropped per critic,
    [64, 64] nets), and evaluate.py's loader reads the run back."""
    sb3_contrib = pytest.importorskip("sb3_contrib")
    model = _train_and_load(tmp_path, "tqc")
    assert isinstance(model, sb3_contrib.TQC)
    assert model.top_quantiles_to_drop_per_net == 2
    assert model.critic.n_quantiles == 25 and model.critic.n_critics == 2


def test_crossq_takes_its_yaml_and_saves_a_crossq_model(tmp_path):
    """crossq.yml's CrossQ settings reach the model (no target networks, the actor every third
    step, the critic wider than the actor), and evaluate.py's loader reads the run back."""
    sb3_contrib = pytest.importorskip("sb3_contrib")
    model = _train_and_load(tmp_path, "crossq")
    assert isinstance(model, sb3_contrib.CrossQ)
    assert model.policy_delay == 3 and not hasattr(model, "critic_target")
    widths = [m.out_features for m in model.critic.modules() if isinstance(m, __import__("torch").nn.Linear)]
    assert 256 in widths and max(m.out_features for m in model.actor.latent_pi if hasattr(m, "out_features")) == 64
