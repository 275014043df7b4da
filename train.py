"""Train an SB3 agent on damper_env/SemiActiveDamper-v0.

    python train.py --algo sac                 # the main job (defaults: about 12 min on 2 CPU cores)
    python train.py --algo ppo --seed 3 --total-timesteps 50000
    python train.py --algo td3 --env-kwargs damper_mass=0.1 --hyperparams learning_rate=3e-4

Hyperparameters come from ``agents/hyperparams/{algo}.yml`` (rl-baselines3-zoo format);
``--hyperparams k=v`` overrides them. Output goes to
``{log-dir}/{algo}/SemiActiveDamper-v0_seed{seed}_{timestamp}/``:

    model.zip            the final model (also written on Ctrl-C)
    best_model/          best_model.zip: the best periodic evaluation (8 fixed episodes); evaluate.py
                         reports both
    config.yml           the exact configuration used (algo, seed, env kwargs, hyperparameters, versions)
    checkpoints/         periodic checkpoints (CheckpointCallback)
    evaluations.npz      periodic evaluation results
    tb/                  TensorBoard logs (tensorboard --logdir logs)
    monitor.csv          training episode returns (VecMonitor)
"""

from __future__ import annotations

import argparse
import ast
import datetime as _dt
import sys
import time
from pathlib import Path

import numpy as np
import yaml

ALGOS = ("sac", "td3", "ppo")
ENV_ID = "damper_env/SemiActiveDamper-v0"
HYPER_DIR = Path(__file__).resolve().parent / "agents" / "hyperparams"


def parse_kv(items, what: str) -> dict:
    """Parse ``k=v`` pairs; values are Python literals when they parse as such."""
    out = {}
    for item in items or []:
        if "=" not in item:
            raise SystemExit(f"error: {what} entry {item!r} must look like key=value")
        k, v = item.split("=", 1)
        try:
            out[k] = ast.literal_eval(v)
        except (ValueError, SyntaxError):
            out[k] = v
    return out


def load_hyperparams(algo: str, overrides: dict) -> dict:
    path = HYPER_DIR / f"{algo}.yml"
    data = yaml.safe_load(path.read_text())
    if ENV_ID not in data:
        raise SystemExit(f"error: {path} has no entry for {ENV_ID}")
    hp = dict(data[ENV_ID])
    unknown_ok = set(hp) | {"policy_kwargs", "n_timesteps", "n_envs", "noise_type", "noise_std", "normalize",
                            "env_kwargs"}
    for k in overrides:
        if k not in unknown_ok and not _is_algo_kwarg(algo, k):
            raise SystemExit(f"error: unknown hyperparameter {k!r} for {algo}")
    hp.update(overrides)
    return hp


def _is_algo_kwarg(algo: str, name: str) -> bool:
    import inspect

    cls = _algo_class(algo)
    return name in inspect.signature(cls.__init__).parameters


def _algo_class(algo: str):
    from stable_baselines3 import PPO, SAC, TD3

    return {"sac": SAC, "td3": TD3, "ppo": PPO}[algo]


def build_model_kwargs(algo: str, hp: dict, n_actions: int = 1) -> dict:
    """Turn zoo-style hyperparameters into SB3 constructor kwargs."""
    from stable_baselines3.common.noise import NormalActionNoise

    kw = {k: v for k, v in hp.items()
          if k not in ("n_timesteps", "n_envs", "noise_type", "noise_std", "policy", "normalize", "env_kwargs")}
    for key in ("learning_rate", "clip_range"):
        val = kw.get(key)
        if isinstance(val, str) and val.startswith("lin_"):
            start = float(val[4:])
            kw[key] = lambda progress, start=start: progress * start  # zoo's linear schedule to 0
    if isinstance(kw.get("policy_kwargs"), str):
        kw["policy_kwargs"] = eval(kw["policy_kwargs"], {"dict": dict}, {})  # zoo stores it as a string
    if hp.get("noise_type") == "normal":
        kw["action_noise"] = NormalActionNoise(np.zeros(n_actions), hp.get("noise_std", 0.1) * np.ones(n_actions))
    return kw


def make_envs(n_envs: int, seed: int, env_kwargs: dict, vec: str, evaluation: bool = False):
    """Training VecEnv: the native batched adapter (default) or make_vec_env + Monitor.

    The evaluation env replays the same episodes at every evaluation, so that the
    learning curve compares like with like.
    """
    import damper_env  # noqa: F401  (registers the env)

    if vec == "native":
        from stable_baselines3.common.vec_env import VecMonitor

        from damper_env.envs.vector import SB3VecEnv

        return SB3VecEnv(num_envs=n_envs, seed=seed, reseed_on_reset=evaluation, **env_kwargs), VecMonitor
    from stable_baselines3.common.env_util import make_vec_env

    return make_vec_env(ENV_ID, n_envs=n_envs, seed=seed, env_kwargs=env_kwargs), None


def main(argv=None) -> Path:
    ap = argparse.ArgumentParser(description="Train an SB3 agent on " + ENV_ID,
                                 formatter_class=argparse.RawDescriptionHelpFormatter, epilog=__doc__)
    ap.add_argument("--algo", choices=ALGOS, default="sac")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--total-timesteps", type=int, default=None, help="default: n_timesteps of the YAML")
    ap.add_argument("--n-envs", type=int, default=None, help="default: n_envs of the YAML")
    ap.add_argument("--log-dir", default="logs")
    ap.add_argument("--env-kwargs", nargs="*", default=[], metavar="K=V")
    ap.add_argument("--hyperparams", nargs="*", default=[], metavar="K=V")
    ap.add_argument("--device", default="cpu", help="torch device (default cpu: the nets are small)")
    ap.add_argument("--eval-freq", type=int, default=20000, help="timesteps between evaluations")
    ap.add_argument("--eval-episodes", type=int, default=8)
    ap.add_argument("--checkpoint-freq", type=int, default=50000, help="timesteps between checkpoints")
    ap.add_argument("--vec-env", choices=("native", "dummy"), default="native",
                    help="native: batched physics (SB3VecEnv); dummy: make_vec_env of single envs")
    ap.add_argument("--threads", type=int, default=1, help="torch threads (1 is fastest for small nets)")
    ap.add_argument("--no-progress", action="store_true", help="disable the progress bar")
    args = ap.parse_args(argv)

    import torch
    from stable_baselines3.common.callbacks import CallbackList, CheckpointCallback, EvalCallback
    from stable_baselines3.common.utils import set_random_seed

    torch.set_num_threads(max(1, args.threads))
    hp = load_hyperparams(args.algo, parse_kv(args.hyperparams, "--hyperparams"))
    yaml_env_kwargs = hp.get("env_kwargs") or {}
    if not isinstance(yaml_env_kwargs, dict):
        raise SystemExit(f"error: env_kwargs in the {args.algo} hyperparameters must be a mapping, got {yaml_env_kwargs!r}")
    # as in rl-zoo: env_kwargs of the YAML, then --env-kwargs on top
    env_kwargs = {**yaml_env_kwargs, **parse_kv(args.env_kwargs, "--env-kwargs")}
    n_envs = args.n_envs or int(hp.get("n_envs", 1))
    if n_envs < 1:
        raise SystemExit(f"error: --n-envs={n_envs} must be >= 1")
    total = args.total_timesteps if args.total_timesteps is not None else int(hp["n_timesteps"])
    if total < 1:
        raise SystemExit(f"error: --total-timesteps={total} must be >= 1")

    stamp = _dt.datetime.now().strftime("%Y%m%d-%H%M%S")
    base = Path(args.log_dir) / args.algo / f"SemiActiveDamper-v0_seed{args.seed}_{stamp}"
    run_dir, k = base, 1
    while run_dir.exists():
        k += 1
        run_dir = base.with_name(f"{base.name}-{k}")
    run_dir.mkdir(parents=True)
    set_random_seed(args.seed)

    try:
        venv, monitor = make_envs(n_envs, args.seed, env_kwargs, args.vec_env)
    except (TypeError, ValueError) as err:
        raise SystemExit(f"error: bad --env-kwargs: {err}") from None
    if monitor is not None:
        venv = monitor(venv, filename=str(run_dir / "monitor.csv"))
    eval_env, eval_monitor = make_envs(2, args.seed + 10_000, env_kwargs, args.vec_env, evaluation=True)
    if eval_monitor is not None:
        eval_env = eval_monitor(eval_env)
    norm = hp.get("normalize")
    if norm:
        from stable_baselines3.common.vec_env import VecNormalize

        nkw = eval(norm, {}, {}) if isinstance(norm, str) else {}  # zoo stores it as a string
        venv = VecNormalize(venv, **nkw)
        eval_env = VecNormalize(eval_env, training=False, norm_reward=False,
                                **{k: v for k, v in nkw.items() if k != "norm_reward"})

    import stable_baselines3

    import damper_env

    cls = _algo_class(args.algo)
    kw = build_model_kwargs(args.algo, hp)
    config = {
        "algo": args.algo,
        "env_id": ENV_ID,
        "seed": args.seed,
        "total_timesteps": total,
        "n_envs": n_envs,
        "vec_env": args.vec_env,
        "env_kwargs": env_kwargs,
        "hyperparams": hp,
        "device": args.device,
        "torch_threads": args.threads,
        "versions": {"damper_env": damper_env.__version__, "stable_baselines3": stable_baselines3.__version__,
                     "torch": str(torch.__version__), "python": sys.version.split()[0]},
        "started": stamp,
    }
    (run_dir / "config.yml").write_text(yaml.safe_dump(config, sort_keys=False))
    model = cls(hp.get("policy", "MlpPolicy"), venv, seed=args.seed, device=args.device,
                tensorboard_log=str(run_dir / "tb"), verbose=0, **kw)
    per_env = lambda steps: max(1, steps // n_envs)  # noqa: E731  callbacks count vec steps
    callbacks = CallbackList([
        CheckpointCallback(per_env(args.checkpoint_freq), str(run_dir / "checkpoints"), name_prefix="model"),
        EvalCallback(eval_env, n_eval_episodes=args.eval_episodes, eval_freq=per_env(args.eval_freq),
                     best_model_save_path=str(run_dir / "best_model"), log_path=str(run_dir), deterministic=True,
                     verbose=0),
    ])
    print(f"training {args.algo} for {total} steps with {n_envs} envs; writing to {run_dir}")
    t0 = time.time()
    interrupted = False
    try:
        model.learn(total_timesteps=total, callback=callbacks, progress_bar=not args.no_progress,
                    tb_log_name=args.algo)
    except KeyboardInterrupt:
        interrupted = True
        print("\ninterrupted: saving the model before exiting")
    wall = time.time() - t0
    model.save(run_dir / "model.zip")
    if norm:
        venv.save(str(run_dir / "vecnormalize.pkl"))
    config.update({"wall_time_s": round(wall, 1), "timesteps_done": int(model.num_timesteps),
                   "interrupted": interrupted})
    (run_dir / "config.yml").write_text(yaml.safe_dump(config, sort_keys=False))
    print(f"saved {run_dir / 'model.zip'} ({model.num_timesteps} steps, {wall / 60:.1f} min); config in {run_dir / 'config.yml'}")
    return run_dir


if __name__ == "__main__":
    main()
