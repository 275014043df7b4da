"""The envs of a training run: the training VecEnv, the evaluation VecEnv, env ids and names.

``vec="native"`` gives the env's batched physics adapter: ``SB3VecEnv`` for the 1 ms env
(``damper_env.ENV_ID``), ``SB3CycleVecEnv`` for the per-cycle env (``CYCLE_ENV_ID``, since
issue 20; the same episodes, observations and rewards as the single envs, bit for bit);
``vec="dummy"`` gives SB3's ``make_vec_env`` of single envs.
"""

from __future__ import annotations

from damper_env import CYCLE_ENV_ID, ENV_ID, ENV_IDS

__all__ = ["DEFAULT_ENV_ID", "EVAL_SEED_OFFSET", "MAX_SEED", "env_ids", "short_env_name", "make_envs"]

#: what ``python train.py --algo sac`` trains without ``--env``: the per-cycle formulation
#: (README, Results). Change it here, and only here.
DEFAULT_ENV_ID = CYCLE_ENV_ID
#: The evaluation env of a run of seed S uses seed S + EVAL_SEED_OFFSET.
EVAL_SEED_OFFSET = 10_000
#: Seeds go to numpy's legacy seeding (``set_random_seed``), which takes [0, 2**32 - 1].
MAX_SEED = 2**32 - 1 - EVAL_SEED_OFFSET


def env_ids() -> tuple[str, ...]:
    """The env ids that the ``damper_env`` package registers."""
    return tuple(ENV_IDS)


def short_env_name(env_id: str) -> str:
    """``damper_env/SemiActiveDamper-v0`` -> ``SemiActiveDamper-v0`` (the run folder prefix)."""
    return env_id.rsplit("/", 1)[-1]


def make_envs(n_envs: int, seed: int, env_kwargs: dict, vec: str, evaluation: bool = False,
              env_id: str = DEFAULT_ENV_ID):
    """Training VecEnv and the monitor wrapper to put on it: ``(venv, VecMonitor)``.

    ``vec="native"`` gives the env's batched physics adapter (``SB3VecEnv``, ``SB3CycleVecEnv``);
    ``vec="dummy"`` gives SB3's ``make_vec_env`` of single envs.
    The evaluation env (native) replays the same episodes at every evaluation, so that the
    learning curve compares like with like.
    """
    from stable_baselines3.common.vec_env import VecMonitor

    import damper_env  # noqa: F401  (registers the env)

    if vec == "native" and env_id in (ENV_ID, CYCLE_ENV_ID):  # the envs with a batched adapter
        from damper_env.envs import SB3CycleVecEnv, SB3VecEnv

        adapter = SB3VecEnv if env_id == ENV_ID else SB3CycleVecEnv
        return adapter(num_envs=n_envs, seed=seed, reseed_on_reset=evaluation, **env_kwargs), VecMonitor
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


def _vec_monitor_over_monitor(venv, filename=None):
    """VecMonitor on top of make_vec_env's per-env Monitor (which writes no file): one monitor.csv."""
    import warnings

    from stable_baselines3.common.vec_env import VecMonitor

    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message=".*already wrapped with a `Monitor` wrapper.*")
        return VecMonitor(venv, filename=filename)
