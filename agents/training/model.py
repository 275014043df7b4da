"""The SB3 model of a training run, and the budget it actually runs."""

from __future__ import annotations

import math

import numpy as np

from .hyperparams import ConfigError, algo_class, build_model_kwargs, check_hyperparams

__all__ = ["build_model", "rollout_size", "budget_that_runs", "callback_frequencies"]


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
    policy = hp.get("policy", "MlpPolicy")
    if policy == "AsymmetricMlpPolicy":  # agents.asymmetric: the actor does not see the context
        if algo != "sac":
            raise ConfigError(f"policy {policy!r} is SAC's; got algo {algo!r}")
        from ..asymmetric import AsymmetricSACPolicy

        policy = AsymmetricSACPolicy
    elif policy == "ResidualMlpPolicy":  # agents.residual: starts at the zero action, actor held at first
        if algo != "sac":
            raise ConfigError(f"policy {policy!r} is SAC's; got algo {algo!r}")
        from ..residual import ResidualSACPolicy

        policy = ResidualSACPolicy
    try:
        return cls(policy, venv, seed=seed, device=device, tensorboard_log=tensorboard_log,
                   verbose=0, **kw)
    except (TypeError, ValueError, AssertionError, KeyError) as err:
        msg = " ".join(str(err).split())
        raise ConfigError(f"SB3 refused the {algo} hyperparameters: {type(err).__name__}: {msg}") from None


def rollout_size(model) -> int:
    """Timesteps per rollout: SB3's ``learn`` stops, updates PPO's policy, and changes what an
    evaluation sees, only between rollouts. PPO collects ``n_steps`` vector steps per rollout;
    SAC and TD3 collect ``train_freq`` vector steps (with a ``train_freq`` in episodes: one,
    the least it can be)."""
    from stable_baselines3.common.on_policy_algorithm import OnPolicyAlgorithm
    from stable_baselines3.common.type_aliases import TrainFrequencyUnit

    if isinstance(model, OnPolicyAlgorithm):
        vec_steps = model.n_steps
    else:
        tf = model.train_freq
        vec_steps = tf.frequency if tf.unit == TrainFrequencyUnit.STEP else 1
    return int(model.n_envs) * int(vec_steps)


def _whole(steps: int, chunk: int) -> int:
    return int(math.ceil(steps / chunk) * chunk)


def budget_that_runs(model, total_timesteps: int) -> int:
    """The timesteps that ``model.learn(total_timesteps)`` actually runs: the requested ones
    rounded up to whole rollouts (:func:`rollout_size`; PPO's 8 x 1000 for the 1 ms env)."""
    return _whole(total_timesteps, rollout_size(model))


def callback_frequencies(budget: int, rollout: int = 1, eval_freq: int | None = None,
                         checkpoint_freq: int | None = None) -> tuple[int, int]:
    """(eval_freq, checkpoint_freq) in timesteps: the given ones, else 20 evaluations and 10
    checkpoints over ``budget``, the budget that runs (:func:`budget_that_runs`), each rounded
    up to whole rollouts of ``rollout`` timesteps (within a rollout the policy a callback
    would see again is the same: PPO's changes only between rollouts)."""
    if eval_freq is None:  # 20 evaluations over the run: 20k steps for the 400k-step 1 ms default
        eval_freq = _whole(max(1, budget // 20), rollout)
    if checkpoint_freq is None:
        checkpoint_freq = _whole(max(1, budget // 10), rollout)
    return eval_freq, checkpoint_freq
