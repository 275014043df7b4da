"""Hyperparameters of a training run: the zoo-format YAML of each algorithm, their checks,
``k=v`` flags, and the SB3 constructor kwargs they make.

``agents/hyperparams/{algo}.yml`` has one entry per env id (rl-baselines3-zoo format).
Errors raise :class:`ConfigError` (a ``ValueError``) with a one-line message that names the
argument, its value and what is allowed.
"""

from __future__ import annotations

import ast
import inspect
import math
from pathlib import Path

import numpy as np
import yaml

from damper_env import ENV_ID

from .envs import DEFAULT_ENV_ID

__all__ = ["ALGOS", "HYPER_DIR", "ConfigError", "parse_kv", "algo_class", "default_env_for", "load_hyperparams", "hyperparams_path",
           "check_hyperparams", "build_model_kwargs"]

#: the algorithms that train.py trains and evaluate.py loads: SB3's, and CrossQ and TQC from
#: sb3-contrib (an optional extra: ``pip install -e ".[contrib]"``)
ALGOS = ("sac", "td3", "ppo", "crossq", "tqc")
#: the sb3-contrib algorithms of ALGOS, by their class names
_CONTRIB = {"crossq": "CrossQ", "tqc": "TQC"}
HYPER_DIR = Path(__file__).resolve().parents[1] / "hyperparams"

# zoo keys that are not SB3 constructor kwargs
_ZOO_KEYS = ("n_timesteps", "n_envs", "noise_type", "noise_std", "policy", "normalize", "env_kwargs")
_AMBIGUOUS_BOOLS = ("yes", "no", "on", "off", "y", "n")


class ConfigError(ValueError):
    """A bad argument, hyperparameter or env kwarg; the message is one line."""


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

    if algo in _CONTRIB:
        try:
            import sb3_contrib
        except ImportError:
            raise ConfigError(f"algo {algo!r} needs sb3-contrib, which is not installed: "
                              "pip install -e \".[contrib]\"") from None
        return getattr(sb3_contrib, _CONTRIB[algo])
    try:
        return {"sac": SAC, "td3": TD3, "ppo": PPO}[algo]
    except KeyError:
        raise ConfigError(f"algo {algo!r} is not one of {', '.join(ALGOS)}") from None


def _is_algo_kwarg(algo: str, name: str) -> bool:
    return name in inspect.signature(algo_class(algo).__init__).parameters


def hyperparams_path(algo: str, conf_file: str | Path | None = None) -> Path:
    """The YAML of the hyperparameters: ``conf_file`` if given (``train.py --conf-file``, as
    rl-zoo's flag), else ``agents/hyperparams/{algo}.yml``; a missing file is a ConfigError."""
    if conf_file is None:
        return HYPER_DIR / f"{algo}.yml"
    path = Path(conf_file)
    if not path.is_file():
        raise ConfigError(f"--conf-file {str(conf_file)!r} is not a file: give a YAML of hyperparameters in the "
                          "format of agents/hyperparams/sac.yml")
    return path


def _read_yaml(path: Path) -> dict:
    try:
        data = yaml.safe_load(path.read_text())
    except yaml.YAMLError as err:
        raise ConfigError(f"{path} is not valid YAML: {' '.join(str(err).split())}") from None
    if not isinstance(data, dict):
        raise ConfigError(f"{path} must map env ids to hyperparameters, got {type(data).__name__}")
    return data


def default_env_for(algo: str, conf_file: str | Path | None = None) -> str:
    """``DEFAULT_ENV_ID`` when the algorithm's YAML has hyperparameters for it (SAC), else the 1 ms env."""
    path = hyperparams_path(algo, conf_file)
    data = _read_yaml(path) if path.exists() else {}
    return DEFAULT_ENV_ID if DEFAULT_ENV_ID in data else ENV_ID


def load_hyperparams(algo: str, overrides: dict, env_id: str = DEFAULT_ENV_ID,
                     conf_file: str | Path | None = None) -> dict:
    """The entry ``env_id`` of ``agents/hyperparams/{algo}.yml`` (zoo format), or of ``conf_file``,
    with ``overrides`` on top."""
    if algo not in ALGOS:
        raise ConfigError(f"algo {algo!r} is not one of {', '.join(ALGOS)}")
    path = hyperparams_path(algo, conf_file)
    data = _read_yaml(path)
    if env_id not in data:
        raise ConfigError(f"{path} has no entry for {env_id} (it has: {', '.join(map(str, data))})")
    hp = dict(data[env_id])
    unknown_ok = set(hp) | {"policy_kwargs", *_ZOO_KEYS}
    for k in overrides:
        if k not in unknown_ok and not _is_algo_kwarg(algo, k):
            raise ConfigError(f"unknown hyperparameter {k!r} for {algo}")
    hp.update(overrides)
    return hp


# ---------------------------------------------------------------- checks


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
    "target_entropy": (lambda v: v == "auto" or _is_num(v), "'auto' or a number"),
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
            if algo == "sac" or algo in _CONTRIB:  # SAC and its contrib relatives take "auto"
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
