"""The passive damper's return on a run's evaluation episodes (the learning curve's reference)."""

from __future__ import annotations

from ..policies import ConstantPolicy

__all__ = ["passive_eval_return"]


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
    mean, _ = evaluate_policy(ConstantPolicy(action), eval_env, n_eval_episodes=n_episodes, deterministic=True,
                              warn=False)
    return float(mean)
