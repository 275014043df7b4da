"""One training run as an object with ``setup`` / ``learn`` / ``save``, after rl-zoo's
``ExperimentManager``; :func:`train_one` runs the three.

``setup`` checks everything (the hyperparameters by building the model on the real env)
before it creates the run folder ``{log_dir}/{algo}/{env short name}_seed{seed}_{timestamp}/``,
then builds the envs, the model and the callbacks, and leaves no folder behind if any of
that fails. ``learn`` trains; on Ctrl-C it saves the model and raises
:class:`TrainingInterrupted`, on any other exception it saves the model (and
vecnormalize.pkl) and re-raises. ``save`` writes the model, config.yml and the learning curve.
"""

from __future__ import annotations

import contextlib
import datetime as _dt
import shutil
import signal
import sys
import threading
import time
import traceback
from pathlib import Path

import numpy as np
import yaml

from damper_env.envs.feedforward import RESIDUAL_KWARGS

from .baseline import passive_eval_return
from .envs import DEFAULT_ENV_ID, EVAL_SEED_OFFSET, env_ids, make_envs, short_env_name
from .hyperparams import ConfigError, check_hyperparams, load_hyperparams
from .model import budget_that_runs, build_model, callback_frequencies, rollout_size
from .plotting import plot_learning_curve
from .provenance import git_state, versions

__all__ = ["TrainingRun", "TrainingInterrupted", "train_one", "check_config"]


class TrainingInterrupted(KeyboardInterrupt):
    """Ctrl-C during training, raised after the model was saved; ``run_dir`` is the run folder."""

    def __init__(self, run_dir: Path):
        super().__init__(f"training interrupted; model saved in {run_dir}")
        self.run_dir = run_dir
        self.task_result = str(run_dir)  # picked up by agents.parallel.run_tasks


def _is_int(v) -> bool:
    return isinstance(v, (int, np.integer)) and not isinstance(v, bool)


def _check_log_dir(log_dir: Path, algo: str) -> None:
    for p in (log_dir, log_dir / algo):
        if p.exists() and not p.is_dir():
            raise ConfigError(f"--log-dir {str(log_dir)!r}: {str(p)!r} exists and is not a directory")


def _resolve(algo, env_id, total_timesteps, n_envs, env_kwargs, hyperparams, conf_file=None):
    """(hyperparameters, env kwargs, n_envs, budget) of a run, checked."""
    if env_id not in env_ids():
        raise ConfigError(f"--env {env_id!r} is not one of {', '.join(env_ids())}")
    hp = load_hyperparams(algo, hyperparams or {}, env_id=env_id, conf_file=conf_file)
    check_hyperparams(algo, hp)
    yaml_env_kwargs = hp.get("env_kwargs") or {}
    # env_kwargs of the YAML, then --env-kwargs on top (merged; rl-zoo's --env-kwargs replaces the YAML's)
    env_kwargs = {**yaml_env_kwargs, **(env_kwargs or {})}
    n_envs = int(hp.get("n_envs", 1)) if n_envs is None else n_envs
    if not _is_int(n_envs) or n_envs < 1:
        raise ConfigError(f"--n-envs {n_envs!r} is not allowed: it must be an integer >= 1")
    total = int(hp["n_timesteps"]) if total_timesteps is None else total_timesteps
    if not _is_int(total) or total < 1:
        raise ConfigError(f"--total-timesteps {total!r} is not allowed: it must be an integer >= 1")
    return hp, env_kwargs, n_envs, total


def _make_train_env(n_envs, seed, env_kwargs, vec_env, env_id):
    try:
        return make_envs(n_envs, seed, env_kwargs, vec_env, env_id=env_id)
    except (TypeError, ValueError) as err:
        raise ConfigError(f"bad --env-kwargs: {err}") from None


def _stop_on_interrupt_callback():
    """An SB3 callback that stops ``learn()`` at the next step once ``requested`` is set."""
    from stable_baselines3.common.callbacks import BaseCallback

    class StopOnInterrupt(BaseCallback):
        requested = False

        def _on_step(self) -> bool:
            return not self.requested

    return StopOnInterrupt()


@contextlib.contextmanager
def _sigint_sets_flag(stop):
    """SIGINT sets ``stop.requested`` and raises KeyboardInterrupt, as Python's default handler does.

    The flag makes Ctrl-C reliable: Python drops an exception raised inside a ctypes callback
    or ``__del__`` (seen while numba loads its cache), and training would go on. Ray's
    ``cancel(force=False)`` goes through the same handler (``_thread.interrupt_main``).
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def handler(signum, frame):
        stop.requested = True
        raise KeyboardInterrupt

    previous = signal.signal(signal.SIGINT, handler)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)


def _new_run_dir(log_dir: Path, algo: str, name: str) -> Path:
    """The run folder ``log_dir/algo/name``, or ``name-2``, ``-3``, ... if it exists; created."""
    base = log_dir / algo / name
    run_dir, k = base, 1
    while True:
        try:
            run_dir.mkdir(parents=True)
            return run_dir
        except FileExistsError:
            k += 1
            run_dir = base.with_name(f"{base.name}-{k}")
        except OSError as err:
            raise ConfigError(f"--log-dir {str(log_dir)!r}: cannot create {str(run_dir)!r}: {err}") from None


class TrainingRun:
    """One training run, as ``train.py --seed SEED``: ``setup()``, ``learn()``, ``save()``.

    After ``setup``: ``run_dir``, ``model``, ``venv`` (the training VecEnv, VecNormalize'd if
    the hyperparameters normalize), ``eval_env``, ``config`` (what config.yml records),
    ``callbacks``, ``budget`` (the timesteps that ``learn`` runs: the requested ones rounded up
    to whole rollouts) and the callbacks' ``eval_freq`` / ``checkpoint_freq`` (timesteps).
    """

    def __init__(self, algo: str = "sac", seed: int = 0, env_id: str = DEFAULT_ENV_ID,
                 total_timesteps: int | None = None, n_envs: int | None = None, log_dir: str = "logs",
                 env_kwargs: dict | None = None, hyperparams: dict | None = None, device: str = "cpu",
                 eval_freq: int | None = None, eval_episodes: int = 8, checkpoint_freq: int | None = None,
                 vec_env: str = "native", threads: int = 1, progress: bool = True, command: list[str] | None = None,
                 conf_file: str | None = None):
        self.algo, self.seed, self.env_id = algo, seed, env_id
        self.log_dir = Path(log_dir)
        self.device, self.vec_env, self.threads, self.progress = device, vec_env, threads, progress
        self.eval_episodes = eval_episodes
        self.eval_freq, self.checkpoint_freq = eval_freq, checkpoint_freq
        self.command = list(sys.argv if command is None else command)
        #: what was asked for; ``setup`` resolves it against the YAML (``hp``, ``env_kwargs``, ``n_envs``, ``total``)
        self.requested = dict(total_timesteps=total_timesteps, n_envs=n_envs, env_kwargs=env_kwargs,
                              hyperparams=hyperparams, conf_file=conf_file)
        self.run_dir: Path | None = None
        self.model = None
        self._t0 = None

    # ------------------------------------------------------------ checks

    def check(self) -> None:
        """Everything ``setup`` checks before it creates the run folder, without creating it."""
        _check_log_dir(self.log_dir, self.algo)
        hp, env_kwargs, n_envs, _ = _resolve(self.algo, self.env_id, **self.requested)
        venv, _ = _make_train_env(n_envs, self.seed, env_kwargs, self.vec_env, self.env_id)
        build_model(self.algo, venv, self.seed, hp, device=self.device)
        venv.close()

    # ------------------------------------------------------------ setup

    def setup(self) -> TrainingRun:
        """Check, create the run folder, build the envs, the model and the callbacks."""
        import torch
        from stable_baselines3.common.utils import set_random_seed

        torch.set_num_threads(self.threads)
        _check_log_dir(self.log_dir, self.algo)
        self.hp, self.env_kwargs, self.n_envs, self.total = _resolve(self.algo, self.env_id, **self.requested)
        self.stamp = _dt.datetime.now().strftime("%Y%m%d-%H%M%S")
        set_random_seed(self.seed)
        venv, monitor = _make_train_env(self.n_envs, self.seed, self.env_kwargs, self.vec_env, self.env_id)
        probe = build_model(self.algo, venv, self.seed, self.hp, device=self.device)  # validates on the real env
        self.budget = budget_that_runs(probe, self.total)
        self.eval_freq, self.checkpoint_freq = callback_frequencies(self.budget, rollout_size(probe), self.eval_freq,
                                                                    self.checkpoint_freq)
        del probe  # the run builds its own model, after the envs (same seeding as before)
        self.run_dir = _new_run_dir(self.log_dir, self.algo, f"{short_env_name(self.env_id)}_seed{self.seed}_{self.stamp}")
        try:
            self._build(venv, monitor)
        except BaseException:
            shutil.rmtree(self.run_dir, ignore_errors=True)  # no run folder is left by a setup error
            raise
        return self

    def _build(self, venv, monitor) -> None:
        run_dir, seed, norm = self.run_dir, self.seed, self.hp.get("normalize")
        if monitor is not None:
            venv = monitor(venv, filename=str(run_dir / "monitor.csv"))
        eval_env, eval_monitor = make_envs(2, seed + EVAL_SEED_OFFSET, self.env_kwargs, self.vec_env,
                                           evaluation=True, env_id=self.env_id)
        if eval_monitor is not None:
            eval_env = eval_monitor(eval_env)
        if norm:
            from stable_baselines3.common.vec_env import VecNormalize

            nkw = eval(norm, {}, {}) if isinstance(norm, str) else {}  # zoo stores it as a string
            venv = VecNormalize(venv, **nkw)
            eval_env = VecNormalize(eval_env, training=False, norm_reward=False,
                                    **{k: v for k, v in nkw.items() if k != "norm_reward"})
        self.venv, self.eval_env = venv, eval_env
        self.config = self._config()
        self.config["passive_eval_return"] = self._passive_eval_return(eval_env)
        self.model = build_model(self.algo, venv, seed, self.hp, device=self.device,
                                 tensorboard_log=str(run_dir / "tb"))
        self.stop = _stop_on_interrupt_callback()
        self.callbacks = self._callbacks()

    def _passive_eval_return(self, eval_env) -> float:
        """The passive damper's return on the evaluation episodes. With a ``feedforward`` the
        action is a residual on a table, so the passive load is no constant action: it is
        played in the same evaluation episodes of the env without the table."""
        kwargs = self.env_kwargs
        if kwargs.get("feedforward") is not None:
            kwargs = {k: v for k, v in kwargs.items() if k not in RESIDUAL_KWARGS}
            eval_env, _ = make_envs(2, self.seed + EVAL_SEED_OFFSET, kwargs, self.vec_env, evaluation=True,
                                    env_id=self.env_id)
        return passive_eval_return(self.env_id, kwargs, eval_env, self.eval_episodes)

    def _config(self) -> dict:
        return {
            "algo": self.algo,
            "env_id": self.env_id,
            "seed": self.seed,
            "total_timesteps": self.total,
            "n_envs": self.n_envs,
            "vec_env": self.vec_env,
            "env_kwargs": self.env_kwargs,
            "hyperparams": self.hp,
            "device": self.device,
            "torch_threads": self.threads,
            "versions": versions(),
            "started": self.stamp,
            "command": self.command,
            "git": git_state(),
            "timesteps_planned": self.budget,
            "eval_freq": self.eval_freq,
            "checkpoint_freq": self.checkpoint_freq,
            # the hyperparameters' YAML, when train.py --conf-file gave one (its entry is in "hyperparams")
            **({"conf_file": str(self.requested["conf_file"])} if self.requested["conf_file"] else {}),
        }

    def _callbacks(self):
        from stable_baselines3.common.callbacks import CallbackList, CheckpointCallback, EvalCallback

        run_dir = self.run_dir
        per_env = lambda steps: max(1, steps // self.n_envs)  # noqa: E731  callbacks count vec steps
        return CallbackList([
            CheckpointCallback(per_env(self.checkpoint_freq), str(run_dir / "checkpoints"), name_prefix="model"),
            EvalCallback(self.eval_env, n_eval_episodes=self.eval_episodes, eval_freq=per_env(self.eval_freq),
                         best_model_save_path=str(run_dir / "best_model"), log_path=str(run_dir),
                         deterministic=True, verbose=0),
            self.stop,
        ])

    # ------------------------------------------------------------ learn

    def learn(self) -> Path:
        """Train for the budget; saves the model however training ends. Returns the run folder."""
        run_dir = self.run_dir
        print(f"training {self.algo} for {self.total} steps with {self.n_envs} envs; writing to {run_dir}",
              flush=True)
        self._t0 = time.time()
        try:
            with _sigint_sets_flag(self.stop):
                # from here on, Ctrl-C or a crash saves the model: config.yml marks a run that has a model
                self._write_config()
                self.model.learn(total_timesteps=self.total, callback=self.callbacks, progress_bar=self.progress,
                                 tb_log_name=self.algo)
            if self.stop.requested:  # the KeyboardInterrupt was swallowed; learn() stopped at the flag
                raise KeyboardInterrupt
        except KeyboardInterrupt:
            print("\ninterrupted: saving the model before exiting", flush=True)
            self.save("interrupted")
            raise TrainingInterrupted(run_dir) from None
        except Exception as err:
            print(f"\ntraining failed ({type(err).__name__}): saving the model before re-raising",
                  file=sys.stderr, flush=True)
            self.save("failed", err)
            if hasattr(err, "add_note"):
                err.add_note(f"run folder: {run_dir} (model saved)")
            try:
                err.task_result = str(run_dir)  # picked up by agents.parallel.run_tasks
            except AttributeError:
                pass
            raise
        self.save("completed")
        return run_dir

    # ------------------------------------------------------------ save

    def _write_config(self) -> None:
        (self.run_dir / "config.yml").write_text(yaml.safe_dump(self.config, sort_keys=False))

    def save(self, status: str = "completed", error: BaseException | None = None) -> None:
        """The model (and vecnormalize.pkl), config.yml with the outcome, the learning curve."""
        run_dir, model, config = self.run_dir, self.model, self.config
        wall = time.time() - (self._t0 if self._t0 is not None else time.time())
        model.save(run_dir / "model.zip")
        if self.hp.get("normalize"):
            self.venv.save(str(run_dir / "vecnormalize.pkl"))
        config.update({"wall_time_s": round(wall, 1), "timesteps_done": int(model.num_timesteps),
                       "interrupted": status == "interrupted"})
        if error is not None:
            config["error"] = "".join(traceback.format_exception_only(type(error), error)).strip()
        ev = run_dir / "evaluations.npz"
        if ev.exists():
            config["final_eval_return"] = float(np.load(ev)["results"][-1].mean())
        self._write_config()
        try:
            plot_learning_curve(run_dir, config.get("passive_eval_return"))
        except Exception as err:  # noqa: BLE001  a plot must never lose a run
            print(f"warning: learning_curve.png not written: {err}", file=sys.stderr)
        print(f"saved {run_dir / 'model.zip'} ({model.num_timesteps} steps, {wall / 60:.1f} min); "
              f"config in {run_dir / 'config.yml'}", flush=True)


def check_config(algo: str = "sac", seed: int = 0, env_id: str = DEFAULT_ENV_ID, total_timesteps=None,
                 n_envs=None, log_dir="logs", env_kwargs=None, hyperparams=None, device="cpu",
                 vec_env="native", **_ignored) -> None:
    """Everything :func:`train_one` checks before it creates the run folder, without creating it."""
    TrainingRun(algo=algo, seed=seed, env_id=env_id, total_timesteps=total_timesteps, n_envs=n_envs,
                log_dir=log_dir, env_kwargs=env_kwargs, hyperparams=hyperparams, device=device,
                vec_env=vec_env).check()


def train_one(*args, **kwargs) -> Path:
    """One training run, as ``train.py --seed SEED``: ``TrainingRun(*args, **kwargs)`` set up
    and trained (the same arguments, in the same order: algo, seed, env_id, total_timesteps,
    n_envs, log_dir, env_kwargs, hyperparams, device, eval_freq, eval_episodes,
    checkpoint_freq, vec_env, threads, progress, command, conf_file); returns the run folder."""
    return TrainingRun(*args, **kwargs).setup().learn()
