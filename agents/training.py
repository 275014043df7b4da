"""The reusable pieces of ``train.py``: hyperparameters, envs, the SB3 model and one training run.

``train.py`` is a thin command line over this module. Other code can use it too, e.g. to
build the *untrained* policy that a training run of a given seed starts from::

    from agents.training import DEFAULT_ENV_ID, build_model, load_hyperparams, make_envs

    hp = load_hyperparams("sac", {})                       # agents/hyperparams/sac.yml, as train.py
    venv, _ = make_envs(int(hp["n_envs"]), seed, hp.get("env_kwargs") or {}, "native")
    model = build_model("sac", venv, seed, hp)             # same seeding as train.py --seed SEED

Errors in the configuration raise :class:`ConfigError` (a ``ValueError``) with a one-line
message that names the argument, its value and what is allowed.
"""

from __future__ import annotations

import ast
import contextlib
import datetime as _dt
import inspect
import math
import shutil
import signal
import subprocess
import sys
import threading
import time
import traceback
from importlib import metadata
from pathlib import Path

import numpy as np
import yaml

from damper_env import CYCLE_ENV_ID, ENV_ID

ALGOS = ("sac", "td3", "ppo")
#: The env that ``train.py`` trains on without ``--env``: change it here, and only here.
#: the 1 ms benchmark env
ENV_1MS = ENV_ID
#: what ``python train.py --algo sac`` trains: the per-cycle formulation (README, Results)
DEFAULT_ENV_ID = CYCLE_ENV_ID
#: The env id that the native batched SB3 adapter (``SB3VecEnv``) implements.
NATIVE_VEC_ENV_ID = ENV_ID
HYPER_DIR = Path(__file__).resolve().parent / "hyperparams"
#: The evaluation env of a run of seed S uses seed S + EVAL_SEED_OFFSET.
EVAL_SEED_OFFSET = 10_000
#: Seeds go to numpy's legacy seeding (``set_random_seed``), which takes [0, 2**32 - 1].
MAX_SEED = 2**32 - 1 - EVAL_SEED_OFFSET

# zoo keys that are not SB3 constructor kwargs
_ZOO_KEYS = ("n_timesteps", "n_envs", "noise_type", "noise_std", "policy", "normalize", "env_kwargs")
_AMBIGUOUS_BOOLS = ("yes", "no", "on", "off", "y", "n")


class ConfigError(ValueError):
    """A bad argument, hyperparameter or env kwarg; the message is one line."""


class TrainingInterrupted(KeyboardInterrupt):
    """Ctrl-C during training, raised after the model was saved; ``run_dir`` is the run folder."""

    def __init__(self, run_dir: Path):
        super().__init__(f"training interrupted; model saved in {run_dir}")
        self.run_dir = run_dir
        self.task_result = str(run_dir)  # picked up by agents.parallel.run_tasks


def env_ids() -> tuple[str, ...]:
    """The env ids that the ``damper_env`` package registers (``damper_env.ENV_IDS`` if defined)."""
    import damper_env

    return tuple(getattr(damper_env, "ENV_IDS", (damper_env.ENV_ID,)))


def short_env_name(env_id: str) -> str:
    """``damper_env/SemiActiveDamper-v0`` -> ``SemiActiveDamper-v0`` (the run folder prefix)."""
    return env_id.rsplit("/", 1)[-1]


def parse_kv(items, what: str) -> dict:
    """Parse ``k=v`` pairs; values are Python literals when they parse as such.

    ``true``/``false`` in any case are booleans (as in YAML); ``yes``/``no``/``on``/``off``
    are refused as ambiguous; anything else that is not a literal stays a string
    (quote it, ``k='true'``, to pass a string that looks like a literal).
    """
    out = {}
    for item in items or []:
        if "=" not in item:
            raise ConfigError(f"{what} entry {item!r} must look like key=value")
        k, v = item.split("=", 1)
        if not k.strip():
            raise ConfigError(f"{what} entry {item!r} has an empty key; it must look like key=value")
        try:
            out[k] = ast.literal_eval(v)
        except (ValueError, SyntaxError):
            low = v.strip().lower()
            if low in ("true", "false"):
                out[k] = low == "true"
            elif low in _AMBIGUOUS_BOOLS:
                raise ConfigError(f"{what} {k}={v!r} is ambiguous: write true or false for a boolean, "
                                  f"or quote it ({k}=\"'{v}'\") for a string") from None
            else:
                out[k] = v
    return out


def algo_class(algo: str):
    from stable_baselines3 import PPO, SAC, TD3

    try:
        return {"sac": SAC, "td3": TD3, "ppo": PPO}[algo]
    except KeyError:
        raise ConfigError(f"algo {algo!r} is not one of {', '.join(ALGOS)}") from None


def _is_algo_kwarg(algo: str, name: str) -> bool:
    return name in inspect.signature(algo_class(algo).__init__).parameters


def default_env_for(algo: str) -> str:
    """``DEFAULT_ENV_ID`` when the algorithm's YAML has hyperparameters for it (SAC), else the 1 ms env."""
    path = HYPER_DIR / f"{algo}.yml"
    data = yaml.safe_load(path.read_text()) if path.exists() else {}
    return DEFAULT_ENV_ID if DEFAULT_ENV_ID in (data or {}) else ENV_1MS


def load_hyperparams(algo: str, overrides: dict, env_id: str = DEFAULT_ENV_ID) -> dict:
    """The entry ``env_id`` of ``agents/hyperparams/{algo}.yml`` (zoo format), with ``overrides`` on top."""
    if algo not in ALGOS:
        raise ConfigError(f"algo {algo!r} is not one of {', '.join(ALGOS)}")
    path = HYPER_DIR / f"{algo}.yml"
    data = yaml.safe_load(path.read_text())
    if env_id not in data:
        raise ConfigError(f"{path} has no entry for {env_id} (it has: {', '.join(map(str, data))})")
    hp = dict(data[env_id])
    unknown_ok = set(hp) | {"policy_kwargs", *_ZOO_KEYS}
    for k in overrides:
        if k not in unknown_ok and not _is_algo_kwarg(algo, k):
            raise ConfigError(f"unknown hyperparameter {k!r} for {algo}")
    hp.update(overrides)
    return hp


# ---------------------------------------------------------------- hyperparameter checks


def _is_num(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def _is_int(v) -> bool:
    return isinstance(v, (int, np.integer)) and not isinstance(v, bool)


def _lin(v) -> bool:
    if not (isinstance(v, str) and v.startswith("lin_")):
        return False
    try:
        x = float(v[4:])
    except ValueError:
        return False
    return math.isfinite(x) and x > 0


def _auto_coef(v) -> bool:
    if v == "auto":
        return True
    if isinstance(v, str) and v.startswith("auto_"):
        try:
            x = float(v[5:])
        except ValueError:
            return False
        return math.isfinite(x) and x > 0
    return False


def _train_freq(v) -> bool:
    if _is_int(v):
        return v >= 1
    return (isinstance(v, (list, tuple)) and len(v) == 2 and _is_int(v[0]) and v[0] >= 1
            and v[1] in ("step", "episode"))


_CHECKS = {
    "learning_rate": (lambda v: (_is_num(v) and v > 0) or _lin(v), "a number > 0 or 'lin_<number > 0>'"),
    "clip_range": (lambda v: (_is_num(v) and v > 0) or _lin(v), "a number > 0 or 'lin_<number > 0>'"),
    "batch_size": (lambda v: _is_int(v) and v >= 1, "an integer >= 1"),
    "buffer_size": (lambda v: _is_int(v) and v >= 1, "an integer >= 1"),
    "learning_starts": (lambda v: _is_int(v) and v >= 0, "an integer >= 0"),
    "gamma": (lambda v: _is_num(v) and 0 < v <= 1, "a number in (0, 1]"),
    "tau": (lambda v: _is_num(v) and 0 < v <= 1, "a number in (0, 1]"),
    "gae_lambda": (lambda v: _is_num(v) and 0 <= v <= 1, "a number in [0, 1]"),
    "train_freq": (_train_freq, "an integer >= 1 or [n >= 1, 'step' or 'episode']"),
    "gradient_steps": (lambda v: _is_int(v) and (v >= 1 or v == -1), "an integer >= 1, or -1"),
    "n_steps": (lambda v: _is_int(v) and v >= 1, "an integer >= 1"),
    "n_epochs": (lambda v: _is_int(v) and v >= 1, "an integer >= 1"),
    "target_update_interval": (lambda v: _is_int(v) and v >= 1, "an integer >= 1"),
    "policy_delay": (lambda v: _is_int(v) and v >= 1, "an integer >= 1"),
    "target_policy_noise": (lambda v: _is_num(v) and v >= 0, "a number >= 0"),
    "target_noise_clip": (lambda v: _is_num(v) and v >= 0, "a number >= 0"),
    "vf_coef": (lambda v: _is_num(v) and v >= 0, "a number >= 0"),
    "max_grad_norm": (lambda v: _is_num(v) and v > 0, "a number > 0"),
    "sde_sample_freq": (lambda v: _is_int(v) and (v >= 1 or v == -1), "an integer >= 1, or -1"),
    "use_sde": (lambda v: isinstance(v, bool), "true or false"),
    "normalize_advantage": (lambda v: isinstance(v, bool), "true or false"),
    "optimize_memory_usage": (lambda v: isinstance(v, bool), "true or false"),
    "n_timesteps": (lambda v: _is_num(v) and v >= 1 and float(v).is_integer(), "an integer >= 1"),
    "n_envs": (lambda v: _is_int(v) and v >= 1, "an integer >= 1"),
    "noise_type": (lambda v: v in (None, "normal"), "'normal' (or absent)"),
    "noise_std": (lambda v: _is_num(v) and v >= 0, "a number >= 0"),
    "policy": (lambda v: isinstance(v, str), "a policy name such as 'MlpPolicy'"),
    "policy_kwargs": (lambda v: isinstance(v, (dict, str)), "a mapping or a string such as 'dict(net_arch=[64, 64])'"),
    "normalize": (lambda v: isinstance(v, (bool, str)), "true, false or a string of VecNormalize kwargs"),
    "env_kwargs": (lambda v: v is None or isinstance(v, dict), "a mapping"),
}


def check_hyperparams(algo: str, hp: dict) -> None:
    """Check the known numeric and categorical hyperparameters; raise :class:`ConfigError`."""
    for key, value in hp.items():
        if key == "ent_coef":
            if algo == "sac":
                ok, allowed = (_is_num(value) and value >= 0) or _auto_coef(value), \
                    "'auto', 'auto_<number > 0>' or a number >= 0"
            else:
                ok, allowed = _is_num(value) and value >= 0, "a number >= 0"
        elif key == "batch_size" and algo == "ppo":
            ok, allowed = _is_int(value) and value >= 2, "an integer >= 2 (PPO normalizes advantages per batch)"
        elif key in _CHECKS:
            check, allowed = _CHECKS[key]
            ok = check(value)
        else:
            continue
        if not ok:
            raise ConfigError(f"hyperparameter {key}={value!r} is not allowed for {algo}: it must be {allowed}")


def build_model_kwargs(algo: str, hp: dict, n_actions: int = 1) -> dict:
    """Turn zoo-style hyperparameters into SB3 constructor kwargs."""
    from stable_baselines3.common.noise import NormalActionNoise

    kw = {k: v for k, v in hp.items() if k not in _ZOO_KEYS}
    for key in ("learning_rate", "clip_range"):
        val = kw.get(key)
        if isinstance(val, str) and val.startswith("lin_"):
            start = float(val[4:])
            kw[key] = lambda progress, start=start: progress * start  # zoo's linear schedule to 0
    if isinstance(kw.get("policy_kwargs"), str):
        try:
            kw["policy_kwargs"] = eval(kw["policy_kwargs"], {"dict": dict}, {})  # zoo stores it as a string
        except Exception as err:
            raise ConfigError(f"hyperparameter policy_kwargs={hp['policy_kwargs']!r} does not evaluate: "
                              f"{type(err).__name__}: {err}") from None
    if hp.get("noise_type") == "normal":
        kw["action_noise"] = NormalActionNoise(np.zeros(n_actions), hp.get("noise_std", 0.1) * np.ones(n_actions))
    return kw


def make_envs(n_envs: int, seed: int, env_kwargs: dict, vec: str, evaluation: bool = False,
              env_id: str = DEFAULT_ENV_ID):
    """Training VecEnv and the monitor wrapper to put on it: ``(venv, VecMonitor)``.

    ``vec="native"`` on ``NATIVE_VEC_ENV_ID`` gives the batched physics adapter ``SB3VecEnv``;
    ``vec="dummy"``, or any other env id, gives SB3's ``make_vec_env`` of single envs.
    The evaluation env (native) replays the same episodes at every evaluation, so that the
    learning curve compares like with like.
    """
    from stable_baselines3.common.vec_env import VecMonitor

    import damper_env  # noqa: F401  (registers the env)

    if vec == "native" and env_id == NATIVE_VEC_ENV_ID:
        from damper_env.envs.vector import SB3VecEnv

        return SB3VecEnv(num_envs=n_envs, seed=seed, reseed_on_reset=evaluation, **env_kwargs), VecMonitor
    from stable_baselines3.common.env_util import make_vec_env

    venv = make_vec_env(env_id, n_envs=n_envs, seed=seed, env_kwargs=env_kwargs)
    if evaluation:
        venv = _reseed_on_reset(venv, seed)
    return venv, _vec_monitor_over_monitor


def _reseed_on_reset(venv, seed: int):
    """A VecEnv wrapper that reseeds ``venv`` with ``seed`` before every reset, so that an
    evaluation env replays the same episodes (frequencies, phases) at every evaluation."""
    from stable_baselines3.common.vec_env import VecEnvWrapper

    class ReseedOnReset(VecEnvWrapper):
        def reset(self):
            self.venv.seed(seed)
            return self.venv.reset()

        def step_wait(self):
            return self.venv.step_wait()

    return ReseedOnReset(venv)


class _ConstantPolicy:
    """An object with SB3's ``predict`` that always returns one action (for ``evaluate_policy``)."""

    def __init__(self, action):
        self.action = np.asarray(action, np.float32).reshape(1, -1)

    def predict(self, obs, state=None, episode_start=None, deterministic=True):
        return np.repeat(self.action, len(obs), axis=0), None


def passive_eval_return(env_id: str, env_kwargs: dict, eval_env, n_episodes: int) -> float:
    """Mean return of the passive damper (the env's ``passive_action()``: the constant action
    that holds the damper's own centrifugal load) on the evaluation episodes of ``eval_env``,
    the same episodes EvalCallback scores the agent on."""
    import gymnasium as gym
    from stable_baselines3.common.evaluation import evaluate_policy

    import damper_env  # noqa: F401

    env = gym.make(env_id, **env_kwargs)
    action = env.unwrapped.passive_action()
    env.close()
    mean, _ = evaluate_policy(_ConstantPolicy(action), eval_env, n_eval_episodes=n_episodes, deterministic=True,
                              warn=False)
    return float(mean)


def plot_learning_curve(run_dir: Path, passive_return: float | None) -> Path | None:
    """``learning_curve.png`` in the run folder: EvalCallback's mean return against steps, with
    the passive damper's return on the same episodes."""
    path = Path(run_dir) / "evaluations.npz"
    if not path.exists():
        return None
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    d = np.load(path)
    fig, ax = plt.subplots(figsize=(6, 4))
    r = d["results"]
    ax.plot(d["timesteps"], r.mean(1), "o-", label="agent (mean of the evaluation episodes)")
    ax.fill_between(d["timesteps"], r.min(1), r.max(1), alpha=0.2)
    if passive_return is not None:
        ax.axhline(passive_return, color="k", ls="--", label="passive damper, same episodes")
    ax.set_xlabel("training steps")
    ax.set_ylabel("evaluation return")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    out = Path(run_dir) / "learning_curve.png"
    fig.savefig(out, dpi=100)
    plt.close(fig)
    return out


def _vec_monitor_over_monitor(venv, filename=None):
    """VecMonitor on top of make_vec_env's per-env Monitor (which writes no file): one monitor.csv."""
    import warnings

    from stable_baselines3.common.vec_env import VecMonitor

    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message=".*already wrapped with a `Monitor` wrapper.*")
        return VecMonitor(venv, filename=filename)


def build_model(algo: str, venv, seed: int, hp: dict, device: str = "cpu", tensorboard_log: str | None = None):
    """The SB3 model of a training run, untrained: ``set_random_seed(seed)``, then the constructor.

    Same hyperparameters, seeding and constructor call as ``train.py --algo ALGO --seed SEED``
    (``hp`` as returned by :func:`load_hyperparams`). Bad hyperparameters raise :class:`ConfigError`.
    """
    from stable_baselines3.common.utils import set_random_seed

    check_hyperparams(algo, hp)
    cls = algo_class(algo)
    kw = build_model_kwargs(algo, hp, n_actions=int(np.prod(venv.action_space.shape)))
    set_random_seed(seed)
    try:
        return cls(hp.get("policy", "MlpPolicy"), venv, seed=seed, device=device, tensorboard_log=tensorboard_log,
                   verbose=0, **kw)
    except (TypeError, ValueError, AssertionError, KeyError) as err:
        msg = " ".join(str(err).split())
        raise ConfigError(f"SB3 refused the {algo} hyperparameters: {type(err).__name__}: {msg}") from None


# ---------------------------------------------------------------- provenance


def _dist_version(name: str):
    try:
        return metadata.version(name)
    except metadata.PackageNotFoundError:
        return None


def versions() -> dict:
    import stable_baselines3
    import torch

    import damper_env

    out = {"damper_env": damper_env.__version__, "stable_baselines3": stable_baselines3.__version__,
           "torch": str(torch.__version__), "python": sys.version.split()[0]}
    for name in ("gymnasium", "numpy", "scipy", "numba", "ray"):
        out[name] = _dist_version(name)
    return out


def git_state(path: Path | None = None) -> dict | None:
    """``{"commit": sha, "dirty": bool}`` of the checkout holding this package, or None if not a git checkout."""
    root = Path(path) if path is not None else Path(__file__).resolve().parents[1]
    try:
        sha = subprocess.run(["git", "-C", str(root), "rev-parse", "HEAD"], capture_output=True, text=True,
                             timeout=10)
        if sha.returncode != 0:
            return None
        status = subprocess.run(["git", "-C", str(root), "status", "--porcelain", "--untracked-files=no"],
                                capture_output=True, text=True, timeout=30)
    except (OSError, subprocess.SubprocessError):
        return None
    return {"commit": sha.stdout.strip(), "dirty": bool(status.stdout.strip()) if status.returncode == 0 else None}


# ---------------------------------------------------------------- one training run


def _check_log_dir(log_dir: Path, algo: str) -> None:
    for p in (log_dir, log_dir / algo):
        if p.exists() and not p.is_dir():
            raise ConfigError(f"--log-dir {str(log_dir)!r}: {str(p)!r} exists and is not a directory")


def _resolve(algo, env_id, total_timesteps, n_envs, env_kwargs, hyperparams):
    if env_id not in env_ids():
        raise ConfigError(f"--env {env_id!r} is not one of {', '.join(env_ids())}")
    hp = load_hyperparams(algo, hyperparams or {}, env_id=env_id)
    check_hyperparams(algo, hp)
    yaml_env_kwargs = hp.get("env_kwargs") or {}
    # as in rl-zoo: env_kwargs of the YAML, then --env-kwargs on top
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


def check_config(algo: str = "sac", seed: int = 0, env_id: str = DEFAULT_ENV_ID, total_timesteps=None,
                 n_envs=None, log_dir="logs", env_kwargs=None, hyperparams=None, device="cpu",
                 vec_env="native", **_ignored) -> None:
    """Everything :func:`train_one` checks before it creates the run folder, without creating it."""
    _check_log_dir(Path(log_dir), algo)
    hp, env_kwargs, n_envs, _ = _resolve(algo, env_id, total_timesteps, n_envs, env_kwargs, hyperparams)
    venv, _ = _make_train_env(n_envs, seed, env_kwargs, vec_env, env_id)
    build_model(algo, venv, seed, hp, device=device)
    venv.close()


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


def train_one(algo: str = "sac", seed: int = 0, env_id: str = DEFAULT_ENV_ID, total_timesteps: int | None = None,
              n_envs: int | None = None, log_dir: str = "logs", env_kwargs: dict | None = None,
              hyperparams: dict | None = None, device: str = "cpu", eval_freq: int | None = None,
              eval_episodes: int = 8, checkpoint_freq: int | None = None, vec_env: str = "native", threads: int = 1,
              progress: bool = True, command: list[str] | None = None) -> Path:
    """One training run, as ``train.py --seed SEED``; returns the run folder.

    Everything is checked (hyperparameters by building the model on the real env) before the
    run folder ``{log_dir}/{algo}/{env short name}_seed{seed}_{timestamp}/`` is created. On
    Ctrl-C the model is saved and :class:`TrainingInterrupted` raised; on any other exception
    during training the model (and vecnormalize.pkl) is saved and the exception re-raised.
    """
    import torch
    from stable_baselines3.common.callbacks import CallbackList, CheckpointCallback, EvalCallback
    from stable_baselines3.common.utils import set_random_seed

    torch.set_num_threads(threads)
    log_dir = Path(log_dir)
    _check_log_dir(log_dir, algo)
    hp, env_kwargs, n_envs, total = _resolve(algo, env_id, total_timesteps, n_envs, env_kwargs, hyperparams)
    if eval_freq is None:  # 20 evaluations over the run: 20k steps for the 400k-step 1 ms default
        eval_freq = max(1, total // 20)
    if checkpoint_freq is None:
        checkpoint_freq = max(1, total // 10)

    stamp = _dt.datetime.now().strftime("%Y%m%d-%H%M%S")
    set_random_seed(seed)
    venv, monitor = _make_train_env(n_envs, seed, env_kwargs, vec_env, env_id)
    build_model(algo, venv, seed, hp, device=device)  # validation on the real env; the run builds its own

    base = log_dir / algo / f"{short_env_name(env_id)}_seed{seed}_{stamp}"
    run_dir, k = base, 1
    while True:
        try:
            run_dir.mkdir(parents=True)
            break
        except FileExistsError:
            k += 1
            run_dir = base.with_name(f"{base.name}-{k}")
        except OSError as err:
            raise ConfigError(f"--log-dir {str(log_dir)!r}: cannot create {str(run_dir)!r}: {err}") from None

    norm = hp.get("normalize")
    try:
        if monitor is not None:
            venv = monitor(venv, filename=str(run_dir / "monitor.csv"))
        eval_env, eval_monitor = make_envs(2, seed + EVAL_SEED_OFFSET, env_kwargs, vec_env, evaluation=True,
                                           env_id=env_id)
        if eval_monitor is not None:
            eval_env = eval_monitor(eval_env)
        if norm:
            from stable_baselines3.common.vec_env import VecNormalize

            nkw = eval(norm, {}, {}) if isinstance(norm, str) else {}  # zoo stores it as a string
            venv = VecNormalize(venv, **nkw)
            eval_env = VecNormalize(eval_env, training=False, norm_reward=False,
                                    **{k: v for k, v in nkw.items() if k != "norm_reward"})
        config = {
            "algo": algo,
            "env_id": env_id,
            "seed": seed,
            "total_timesteps": total,
            "n_envs": n_envs,
            "vec_env": vec_env,
            "env_kwargs": env_kwargs,
            "hyperparams": hp,
            "device": device,
            "torch_threads": threads,
            "versions": versions(),
            "started": stamp,
            "command": list(sys.argv if command is None else command),
            "git": git_state(),
        }
        config["passive_eval_return"] = passive_eval_return(env_id, env_kwargs, eval_env, eval_episodes)
        model = build_model(algo, venv, seed, hp, device=device, tensorboard_log=str(run_dir / "tb"))
        stop = _stop_on_interrupt_callback()
        per_env = lambda steps: max(1, steps // n_envs)  # noqa: E731  callbacks count vec steps
        callbacks = CallbackList([
            CheckpointCallback(per_env(checkpoint_freq), str(run_dir / "checkpoints"), name_prefix="model"),
            EvalCallback(eval_env, n_eval_episodes=eval_episodes, eval_freq=per_env(eval_freq),
                         best_model_save_path=str(run_dir / "best_model"), log_path=str(run_dir),
                         deterministic=True, verbose=0),
            stop,
        ])
    except BaseException:
        shutil.rmtree(run_dir, ignore_errors=True)  # no run folder is left by a setup error
        raise

    print(f"training {algo} for {total} steps with {n_envs} envs; writing to {run_dir}", flush=True)
    t0 = time.time()

    def finish(status: str, error: BaseException | None = None) -> None:
        wall = time.time() - t0
        model.save(run_dir / "model.zip")
        if norm:
            venv.save(str(run_dir / "vecnormalize.pkl"))
        config.update({"wall_time_s": round(wall, 1), "timesteps_done": int(model.num_timesteps),
                       "interrupted": status == "interrupted"})
        if error is not None:
            config["error"] = "".join(traceback.format_exception_only(type(error), error)).strip()
        ev = run_dir / "evaluations.npz"
        if ev.exists():
            res = np.load(ev)["results"]
            config["final_eval_return"] = float(res[-1].mean())
        (run_dir / "config.yml").write_text(yaml.safe_dump(config, sort_keys=False))
        try:
            plot_learning_curve(run_dir, config.get("passive_eval_return"))
        except Exception as err:  # noqa: BLE001  a plot must never lose a run
            print(f"warning: learning_curve.png not written: {err}", file=sys.stderr)
        print(f"saved {run_dir / 'model.zip'} ({model.num_timesteps} steps, {wall / 60:.1f} min); "
              f"config in {run_dir / 'config.yml'}", flush=True)

    try:
        with _sigint_sets_flag(stop):
            # from here on, Ctrl-C or a crash saves the model: config.yml marks a run that has a model
            (run_dir / "config.yml").write_text(yaml.safe_dump(config, sort_keys=False))
            model.learn(total_timesteps=total, callback=callbacks, progress_bar=progress, tb_log_name=algo)
        if stop.requested:  # the KeyboardInterrupt was swallowed; learn() stopped at the flag
            raise KeyboardInterrupt
    except KeyboardInterrupt:
        print("\ninterrupted: saving the model before exiting", flush=True)
        finish("interrupted")
        raise TrainingInterrupted(run_dir) from None
    except Exception as err:
        print(f"\ntraining failed ({type(err).__name__}): saving the model before re-raising",
              file=sys.stderr, flush=True)
        finish("failed", err)
        if hasattr(err, "add_note"):
            err.add_note(f"run folder: {run_dir} (model saved)")
        try:
            err.task_result = str(run_dir)  # picked up by agents.parallel.run_tasks
        except AttributeError:
            pass
        raise
    finish("completed")
    return run_dir


# ---------------------------------------------------------------- many seeds


def train_seed_task(**kwargs) -> str:
    """The Ray task of ``train.py --seeds``: :func:`train_one`, returning the run folder as a string."""
    return str(train_one(**kwargs))


#: What train_many runs for each seed (looked up at call time, so a test can replace it).
SEED_TASK = train_seed_task


def train_many(seeds, *, address: str | None = None, cpus_per_seed: float = 1, **kwargs) -> dict:
    """Train every seed as a Ray task (:func:`agents.parallel.run_tasks`); returns the summary.

    The configuration is checked once in the driver before Ray starts. The summary (also
    written to ``{log_dir}/{algo}/seeds_summary_{timestamp}.json``) has one entry per seed:
    label, seed, status ('ok', 'failed', 'interrupted'), run folder, wall time, error.
    """
    import json

    from agents import parallel

    seeds = list(seeds)
    log_dir = Path(kwargs.pop("log_dir", "logs")).resolve()  # tasks may run in another working directory
    algo = kwargs.get("algo", "sac")
    check_config(seed=seeds[0], log_dir=log_dir, **kwargs)
    kwargs["progress"] = False  # progress bars of parallel tasks would interleave
    kwargs.setdefault("command", list(sys.argv))
    stamp = _dt.datetime.now().strftime("%Y%m%d-%H%M%S")
    t0 = time.time()
    results = parallel.run_tasks(SEED_TASK, [dict(kwargs, seed=s, log_dir=str(log_dir)) for s in seeds],
                                 address=address, num_cpus=cpus_per_seed, labels=[f"seed{s}" for s in seeds])
    summary = {
        "algo": algo,
        "env_id": kwargs.get("env_id", DEFAULT_ENV_ID),
        "started": stamp,
        "ray_address": address,
        "cpus_per_seed": cpus_per_seed,
        "wall_time_s": round(time.time() - t0, 1),
        "command": kwargs["command"],
        "seeds": [{"seed": s, "label": r.label, "status": r.status, "run_dir": r.value,
                   "wall_time_s": None if r.wall_time_s is None else round(r.wall_time_s, 1),
                   "node": r.node, "error": r.error} for s, r in zip(seeds, results)],
    }
    out = log_dir / algo / f"seeds_summary_{stamp}.json"
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(summary, indent=1))
    summary["path"] = str(out)
    print(f"\n{len(seeds)} seeds in {summary['wall_time_s']:.1f} s:")
    for e in summary["seeds"]:
        wall = "-" if e["wall_time_s"] is None else f"{e['wall_time_s']:.1f} s"
        print(f"  seed {e['seed']:>4}  {e['status']:<11}  {wall:>9}  {e['run_dir'] or '(no run folder)'}")
        if e["error"]:
            print("        " + e["error"].strip().splitlines()[-1])
    print(f"summary in {out}")
    return summary
