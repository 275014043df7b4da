"""The reusable pieces of ``train.py``: hyperparameters, envs, the SB3 model and training runs.

* ``hyperparams``: the zoo-format YAML of each algorithm, its checks, ``k=v`` flags;
* ``envs``: the training and evaluation VecEnvs, env ids, ``DEFAULT_ENV_ID``;
* ``baseline``: the passive damper's return on the evaluation episodes;
* ``plotting``: the learning curve;
* ``model``: the SB3 model, the budget it actually runs and the callbacks' frequencies;
* ``provenance``: library versions and the git state;
* ``run``: one run as an object with ``setup`` / ``learn`` / ``save`` (``TrainingRun``, ``train_one``);
* ``seeds``: many seeds as Ray tasks (``train_many``; ``seeds.SEED_TASK`` is what each runs).

``train.py`` is a thin command line over this package. Other code can use it too, e.g. to
build the *untrained* policy that a training run of a given seed starts from::

    from agents.training import DEFAULT_ENV_ID, build_model, load_hyperparams, make_envs

    hp = load_hyperparams("sac", {})                       # agents/hyperparams/sac.yml, as train.py
    venv, _ = make_envs(int(hp["n_envs"]), seed, hp.get("env_kwargs") or {}, "native")
    model = build_model("sac", venv, seed, hp)             # same seeding as train.py --seed SEED

Errors in the configuration raise :class:`ConfigError` (a ``ValueError``) with a one-line
message that names the argument, its value and what is allowed. The names below were
those of the module ``agents.training`` before it became this package.
"""

from .baseline import passive_eval_return
from .envs import DEFAULT_ENV_ID, EVAL_SEED_OFFSET, MAX_SEED, env_ids, make_envs, short_env_name
from .hyperparams import (
    ALGOS,
    HYPER_DIR,
    ConfigError,
    algo_class,
    build_model_kwargs,
    check_hyperparams,
    default_env_for,
    load_hyperparams,
    parse_kv,
)
from .model import budget_that_runs, build_model, callback_frequencies, rollout_size
from .plotting import plot_learning_curve
from .provenance import git_state, versions
from .run import TrainingInterrupted, TrainingRun, check_config, train_one
from .seeds import train_many, train_seed_task

__all__ = [
    "ALGOS", "DEFAULT_ENV_ID", "HYPER_DIR", "EVAL_SEED_OFFSET", "MAX_SEED", "ConfigError", "TrainingInterrupted",
    "TrainingRun", "env_ids", "short_env_name", "parse_kv", "algo_class", "default_env_for", "load_hyperparams",
    "check_hyperparams", "build_model_kwargs", "make_envs", "passive_eval_return", "plot_learning_curve",
    "build_model", "rollout_size", "budget_that_runs", "callback_frequencies", "versions", "git_state", "check_config", "train_one",
    "train_many", "train_seed_task",
]
