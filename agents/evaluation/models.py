"""Trained models for the evaluation: discovery, checks, loading, and one design's evaluation.

Everything here is importable by Ray workers (``agents.parallel.run_tasks``); nothing
imports torch at module import. Models are pickles: load only files you trust.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import yaml

from damper_env import CYCLE_ENV_ID, ENV_ID, ENV_IDS

from ..training.hyperparams import ALGOS, algo_class

__all__ = ["ALGOS", "PHYSICS_KEYS", "PROTOCOL_KEYS", "EvalError", "find_models", "physics_kwargs", "agent_kwargs",
           "physics_identity", "resolve_model_path", "check_model_file", "check_model", "load_model", "env_class",
           "check_spaces", "untrained_sac", "evaluate_model", "evaluate_lookup_table", "run_design", "common_physics",
           "load_run_config"]

#: env arguments that set the physics (and actuator) the baselines must share with the agents;
#: the others (frequency draw, start, observation extras, feedforward) shape training only
PHYSICS_KEYS = ("damper_mass", "excitation_amplitude", "n_elements", "actuation", "physics")
#: env arguments that the evaluation protocol fixes for every design
PROTOCOL_KEYS = ("excitation_frequency", "resonance_fraction", "start", "warmup")


class EvalError(ValueError):
    """A user error (a bad flag, model file or run config), in one line, found before anything
    long runs. An ordinary exception, so that a Ray task raising it is reported 'failed' with
    the message (``agents.parallel``); ``evaluate.py`` prints ``error: <message>`` and exits 1."""


def load_run_config(run_dir: Path) -> dict:
    """The ``config.yml`` of a run folder ({} if it has none)."""
    p = run_dir / "config.yml"
    if not p.exists():
        return {}
    try:
        data = yaml.safe_load(p.read_text())
    except yaml.YAMLError as err:
        raise EvalError(f"{p} is not valid YAML: {err}") from None
    return data if isinstance(data, dict) else {}


def _run_dir(path: Path) -> Path:
    return path.parent.parent if path.parent.name == "best_model" else path.parent


def _complete(run_dir: Path) -> bool:
    """A run that finished its budget (not interrupted, not crashed mid-way)."""
    c = load_run_config(run_dir)
    if c.get("interrupted") or c.get("failed"):
        return False
    done, total = c.get("timesteps_done"), c.get("total_timesteps")
    return done is not None and (total is None or done >= total)


def find_models(log_dir: Path, report=print) -> list[Path]:
    """Newest batch of complete runs per algorithm under ``log_dir``: the newest run and
    every other run of that algorithm with the same config apart from the seed. Runs that
    were interrupted or did not finish are skipped, with a note."""
    found = []
    for algo in ALGOS:
        runs = sorted((log_dir / algo).glob("*/model.zip"), key=lambda p: p.stat().st_mtime)
        skipped = [r for r in runs if not _complete(r.parent)]
        for r in skipped:
            report(f"note: skipping {r.parent} (interrupted or unfinished; pass it with --models to evaluate it)")
        runs = [r for r in runs if _complete(r.parent)]
        if not runs:
            continue
        newest = runs[-1]
        ref = _config_key(newest.parent)
        seeds = {}
        for r in runs:
            if _config_key(r.parent) == ref:
                seeds[_seed(r.parent)] = r  # later runs of the same seed win
        for r in sorted(seeds.values()):
            found.append(r)
            best = r.parent / "best_model" / "best_model.zip"
            if best.exists():
                found.append(best)
    return found


def _config_key(run_dir: Path):
    """The effective training configuration (the YAML's env_kwargs count once, merged into env_kwargs)."""
    c = load_run_config(run_dir)
    key = {k: c.get(k) for k in ("algo", "env_id", "total_timesteps", "n_envs", "env_kwargs", "hyperparams")}
    if isinstance(key["hyperparams"], dict):
        key["hyperparams"] = {k: v for k, v in key["hyperparams"].items() if k != "env_kwargs"}
    return json.dumps(key, sort_keys=True, default=str)


def _seed(run_dir: Path):
    return load_run_config(run_dir).get("seed")


def physics_kwargs(env_kwargs: dict) -> dict:
    """The part of a run's env arguments that sets the physics the baselines must share."""
    return {k: env_kwargs[k] for k in PHYSICS_KEYS if k in env_kwargs}


def agent_kwargs(env_kwargs: dict) -> dict:
    """A run's env arguments for the evaluation: all but those the protocol fixes."""
    return {k: v for k, v in env_kwargs.items() if k not in PROTOCOL_KEYS}


def physics_identity(env_kwargs: dict):
    """What two physics configurations must share to be the same: the validated scenario
    and the actuation mode (so that damper_mass=0.2 and no damper_mass compare equal)."""
    from damper_env.envs.semi_active import make_config

    try:
        cfg = make_config(**physics_kwargs(env_kwargs))
    except (TypeError, ValueError) as err:
        raise EvalError(f"env_kwargs {physics_kwargs(env_kwargs)!r}: {err}") from None
    return (cfg.scenario, cfg.actuation)


def resolve_model_path(p: Path) -> Path:
    """A model file given as itself or as its run folder (``model.zip`` inside); it must exist."""
    if p.is_dir():
        p = p / "model.zip"
    if not p.exists():
        raise EvalError(f"--models: {p} does not exist (give model .zip files or run folders holding model.zip)")
    return p


def check_model_file(path: Path) -> dict:
    """Cheap checks of a model file and its run, before anything long runs; returns the run's config."""
    import zipfile

    if not zipfile.is_zipfile(path):
        raise EvalError(f"--models: {path} is not an SB3 model (not a zip file)")
    with zipfile.ZipFile(path) as z:
        names = set(z.namelist())
        if "data" not in names or "policy.pth" not in names:
            raise EvalError(f"--models: {path} is not an SB3 model zip (needs 'data' and 'policy.pth'; has "
                            f"{sorted(names)[:5]})")
    run_dir = _run_dir(path)
    cfg = load_run_config(run_dir)
    algo = cfg.get("algo") or next((a for a in ALGOS if a in str(path).lower()), None)
    if algo not in ALGOS:
        raise EvalError(f"--models: cannot tell the algorithm of {path}; it needs the config.yml of its run beside it")
    cfg = dict(cfg, algo=algo)
    return cfg


def load_model(path: Path, cfg: dict | None = None):
    """(model, algo, config, VecNormalize or None) of a model file; raises EvalError on a bad file."""
    path = resolve_model_path(Path(path))
    cfg = cfg if cfg is not None else check_model_file(path)
    algo = cfg["algo"]
    try:
        model = algo_class(algo).load(str(path), device="cpu")
    except Exception as err:  # noqa: BLE001  a corrupt or foreign zip: report it in one line
        raise EvalError(f"--models: {path} does not load as a {algo.upper()} model: {type(err).__name__}: {err}") from None
    norm = None
    vn_path = _run_dir(path) / "vecnormalize.pkl"
    if vn_path.exists():
        import pickle

        with open(vn_path, "rb") as fh:
            norm = pickle.load(fh)  # noqa: S301  trusted files only (README)
        norm.training = False
    return model, algo, cfg, norm


def check_model(path: Path, cfg: dict | None = None) -> dict:
    """The driver's checks of a model file before anything long runs, without building the
    model (``load_model`` does that on the workers): its saved data and weights load, its
    policy class is one of its algorithm's, its vecnormalize.pkl (if any) loads, and its
    spaces are those of its run's env. Returns the run's config; raises EvalError."""
    from types import SimpleNamespace

    from stable_baselines3.common.save_util import load_from_zip_file

    path = resolve_model_path(Path(path))
    cfg = cfg if cfg is not None else check_model_file(path)
    algo = cfg["algo"]
    try:
        data, _, _ = load_from_zip_file(str(path), device="cpu", print_system_info=False)
    except Exception as err:  # noqa: BLE001  a corrupt or foreign zip: report it in one line
        raise EvalError(f"--models: {path} does not load as a {algo.upper()} model: {type(err).__name__}: {err}") from None
    policies = tuple(set(algo_class(algo).policy_aliases.values()))
    pc = data.get("policy_class")
    if not (isinstance(pc, type) and issubclass(pc, policies)):
        raise EvalError(f"--models: {path} does not load as a {algo.upper()} model: its policy is "
                        f"{getattr(pc, '__name__', pc)!r}, not one of {sorted(c.__name__ for c in policies)}")
    vn_path = _run_dir(path) / "vecnormalize.pkl"
    if vn_path.exists():
        import pickle

        try:
            with open(vn_path, "rb") as fh:
                pickle.load(fh)  # noqa: S301  trusted files only (README)
        except Exception as err:  # noqa: BLE001
            raise EvalError(f"--models: {vn_path} does not load: {type(err).__name__}: {err}") from None
    spaces = SimpleNamespace(observation_space=data.get("observation_space"), action_space=data.get("action_space"))
    if spaces.observation_space is None or spaces.action_space is None:
        raise EvalError(f"--models: {path} does not load as a {algo.upper()} model: its saved data lack its spaces")
    check_spaces(path, spaces, cfg.get("env_kwargs") or {}, cfg.get("env_id"))
    return cfg


def env_class(env_id: str | None):
    """The env class registered for a run's ``env_id`` (None: the 1 ms env of runs made before
    --env existed), from Gymnasium's registry."""
    import gymnasium as gym
    from gymnasium.envs.registration import load_env_creator

    if env_id not in (None, *ENV_IDS):
        raise EvalError(f"env_id {env_id!r} of a run is not one of {list(ENV_IDS)}")
    return load_env_creator(gym.spec(env_id or ENV_ID).entry_point)


def check_spaces(path, model, env_kwargs, env_id=None):
    """The model's observation and action shapes are those of its run's env (else EvalError)."""
    cls = env_class(env_id)
    try:
        env = cls(**agent_kwargs(env_kwargs))
    except (TypeError, ValueError) as err:
        raise EvalError(f"--models: {path}: its run's env_kwargs {env_kwargs!r} are refused by the env: {err}") from None
    if model.observation_space.shape != env.observation_space.shape:
        raise EvalError(f"--models: {path} expects observations of shape {model.observation_space.shape}, but its "
                        f"env gives {env.observation_space.shape} (env_kwargs {env_kwargs!r})")
    if model.action_space.shape != env.action_space.shape:
        raise EvalError(f"--models: {path} acts with shape {model.action_space.shape}, the env takes "
                        f"{env.action_space.shape}")


def untrained_sac(cfg: dict, seed: int):
    """The initial policy of the SAC run with config ``cfg`` and ``seed``: the same
    hyperparameters, env arguments and seeding as its ``train.py`` run, no learning."""
    from ..training import build_model, load_hyperparams, make_envs

    env_kwargs = cfg.get("env_kwargs") or {}
    hp = cfg.get("hyperparams")
    if not isinstance(hp, dict):
        hp = load_hyperparams("sac", {})
    env_id = cfg.get("env_id") or ENV_ID
    venv, _ = make_envs(int(cfg.get("n_envs") or hp.get("n_envs", 1)), seed, env_kwargs, cfg.get("vec_env", "native"),
                        env_id=env_id)
    return build_model("sac", venv, seed, hp)


def evaluate_model(path: str, freqs, in_band, settings, name: str, untrained: bool = False, context=None):
    """Frequency response of the model at ``path`` (or, with ``untrained``, of its run's
    initial policy) in the env it was trained on, with its run's env arguments and its
    ``vecnormalize.pkl`` if any. A module-level function, so that Ray workers can run it.
    ``context``: a dict of single context values that replaces the run's ``contexts``
    (the evaluation across contexts; None keeps the run's env arguments as they are)."""
    import torch

    from ..policies import sb3_policy
    from .rollouts import evaluate_policy

    torch.set_num_threads(1)
    path = Path(path)
    cfg = check_model_file(path)
    model, algo, cfg, norm = load_model(path, cfg)
    if untrained:
        model = untrained_sac(cfg, cfg.get("seed"))
    env_kwargs = agent_kwargs(cfg.get("env_kwargs") or {})
    if context is not None:
        env_kwargs["contexts"] = dict(context)
    env_id = cfg.get("env_id") or ENV_ID
    env_class(env_id)  # a known env id, else EvalError
    fr = evaluate_policy(env_id, sb3_policy(model, norm), freqs, in_band, settings, env_kwargs, name=name)
    fr.params = {"model": (f"untrained initial policy of {path}" if untrained else str(path)), "algo": algo,
                 "seed": cfg.get("seed"), "env_id": env_id, "vecnormalize": norm is not None}
    if context is not None:
        fr.params["context"] = dict(context)
    return fr


def run_design(kind: str, **kw):
    """One independent evaluation, by kind: 'passive' (``evaluate_passive``), 'controller'
    (``evaluate_controller``) or 'model' (``evaluate_model``); the unit of work that
    ``evaluate.py`` runs in process or spreads over Ray."""
    from .rollouts import evaluate_controller, evaluate_passive

    if kind == "passive":
        return evaluate_passive(**kw)
    if kind == "controller":
        return evaluate_controller(**kw)
    if kind == "model":
        return evaluate_model(**kw)
    if kind == "screen":
        from .screen import run_screen

        return run_screen(kw.pop("screen"), **kw)
    if kind == "schedule_table":
        return evaluate_schedule_table(**kw)
    if kind == "lookup_table":
        return evaluate_lookup_table(**kw)
    raise ValueError(f"kind={kind!r} must be 'passive', 'controller', 'model', 'screen', 'schedule_table' or "
                     "'lookup_table'")


def evaluate_schedule_table(table: dict, freqs, in_band, settings, env_kwargs=None,
                            name: str = "optimal_periodic_schedule"):
    """Frequency response of a table of load schedules ({frequency Hz: {"mean", "cos",
    "sin"}}, N) played open loop in ``SemiActiveDamperCycle-v0``: at each frequency the
    constant action whose schedule is that frequency's (``action_for_schedule``)."""
    from damper_env.envs.per_cycle import SemiActiveDamperCycleEnv

    from .rollouts import evaluate_cycle_policy

    env = SemiActiveDamperCycleEnv(**(env_kwargs or {}))
    scheds = [table[float(f)] for f in freqs]
    actions = np.array([env.action_for_schedule(s["mean"], s["cos"], s["sin"]) for s in scheds])
    fr = evaluate_cycle_policy(lambda obs: actions, freqs, in_band, settings, env_kwargs, name=name)
    fr.params = {"oracle": True, "env_id": CYCLE_ENV_ID, "schedule_per_frequency_N": scheds}
    return fr


def evaluate_lookup_table(table: dict, freqs, in_band, settings, env_kwargs=None, source: str | None = None,
                          name: str = "optimal_schedule_table", interpolation: str = "nearest"):
    """Frequency response of the lookup-table controller (``agents.policies.ScheduleTablePolicy``)
    of ``table`` ({frequency Hz: schedule}, N) in ``SemiActiveDamperCycle-v0``: at each decision
    the table's schedule at the observed frequency (``interpolation``: that of the nearest
    table frequency, or ``"linear"`` between the two nearest). Not an oracle: it reads the
    frequency, as a tachometer would, and plays a model-based table fitted elsewhere
    (``source``)."""
    from damper_env.envs.per_cycle import SemiActiveDamperCycleEnv

    from ..policies import ScheduleTablePolicy
    from .rollouts import evaluate_cycle_policy

    policy = ScheduleTablePolicy(table, SemiActiveDamperCycleEnv(**(env_kwargs or {})), interpolation)
    fr = evaluate_cycle_policy(policy, freqs, in_band, settings, env_kwargs, name=name)
    fitted = [float(f) for f in policy.frequencies]
    fr.params = {"oracle": False, "env_id": CYCLE_ENV_ID, "table": source, "fitted_frequencies_hz": fitted,
                 "disjoint_from_grid": not set(fitted) & {float(f) for f in freqs},
                 "interpolation": interpolation}
    return fr


def common_physics(cli_kwargs: dict, runs) -> dict:
    """The one physics of the agents and their baselines: that of the runs ``runs`` ((path,
    config) of each model), or the physics arguments of ``cli_kwargs`` when there are none.
    Models of different physics, or ``cli_kwargs`` that contradict theirs, raise EvalError."""
    physics = physics_kwargs(cli_kwargs)
    if runs:
        ids = {}
        for path, cfg in runs:
            kw = physics_kwargs(cfg.get("env_kwargs") or {})
            ids.setdefault(physics_identity(kw), (kw, []))[1].append(str(path))
        if len(ids) > 1:
            lines = "; ".join(f"{kw or 'default physics'}: {', '.join(ps)}" for kw, ps in ids.values())
            raise EvalError("the models were trained in different physics, and baselines are computed in the agents' "
                            f"own physics; evaluate each physics in its own call with --models. Groups: {lines}")
        agent_physics = next(iter(ids.values()))[0]
        if cli_kwargs and physics_identity(physics) != physics_identity(agent_physics):
            raise EvalError(f"--env-kwargs {cli_kwargs!r} differ from the physics the models were trained in "
                            f"({agent_physics or 'default'}); drop --env-kwargs to evaluate in the models' physics")
        physics = agent_physics
    else:
        physics_identity(physics)  # validates
    if set(cli_kwargs) - set(PHYSICS_KEYS):
        raise EvalError(f"--env-kwargs: only the physics arguments {list(PHYSICS_KEYS)} apply to baselines; got "
                        f"{sorted(set(cli_kwargs) - set(PHYSICS_KEYS))}")
    return physics
