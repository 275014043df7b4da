"""Train an SB3 agent on a damper_env env (SAC's default: the per-cycle damper_env/SemiActiveDamperCycle-v0).

    python train.py --algo sac                 # the main job: 40k per-cycle decisions, about 6 min on 1 core
    python train.py --algo sac --env damper_env/SemiActiveDamper-v0   # the 1 ms benchmark (400k steps)
    python train.py --algo ppo --seed 3 --total-timesteps 50000
    python train.py --algo td3 --env-kwargs damper_mass=0.1 --hyperparams learning_rate=3e-4
    python train.py --algo sac --seeds 0-9     # ten seeds as Ray tasks (embedded Ray, or --ray-address)

Hyperparameters come from the entry of the env id in ``agents/hyperparams/{algo}.yml``
(rl-baselines3-zoo format); ``--hyperparams k=v`` overrides them. ``k=v`` values are
Python literals, ``true``/``false`` are booleans, anything else is a string. Output goes to
``{log-dir}/{algo}/SemiActiveDamperCycle-v0_seed{seed}_{timestamp}/`` (the env's short name):

    model.zip            the final model (also written on Ctrl-C, then exit code 130, and
                         when training crashes, before the error is re-raised)
    vecnormalize.pkl     the VecNormalize statistics, if the hyperparameters normalize
    best_model/          best_model.zip: the best periodic evaluation (8 fixed episodes); evaluate.py
                         reports both, and the final model is the headline
    learning_curve.png   the evaluation return against steps, with the passive damper's on the same
                         episodes (config.yml: passive_eval_return, final_eval_return)
    config.yml           the exact configuration used (algo, seed, env kwargs, hyperparameters, versions,
                         command line, git commit)
    checkpoints/         periodic checkpoints (CheckpointCallback)
    evaluations.npz      periodic evaluation results
    tb/                  TensorBoard logs (tensorboard --logdir logs)
    monitor.csv          training episode returns (VecMonitor)

With --seeds, every seed writes such a folder, and {log-dir}/{algo}/seeds_summary_{timestamp}.json
lists each seed's folder, wall time and status; the exit code is 1 if any seed failed, 130 on Ctrl-C.
Bad arguments are refused before any run folder is created. Models and vecnormalize.pkl are
pickles: load only files you trust.
"""

from __future__ import annotations

import argparse
import sys

from agents.training import ALGOS, DEFAULT_ENV_ID, MAX_SEED, ConfigError, parse_kv
from damper_env import ENV_ID


def _int_at_least(low: int, high: int | None = None):
    def parse(text: str) -> int:
        allowed = f"an integer >= {low}" if high is None else f"an integer in [{low}, {high}]"
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not allowed: it must be {allowed}") from None
        if value < low or (high is not None and value > high):
            raise argparse.ArgumentTypeError(f"{value} is not allowed: it must be {allowed}")
        return value

    parse.__name__ = "int"
    return parse


def _positive_float(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        value = float("nan")
    if not value > 0 or value == float("inf"):
        raise argparse.ArgumentTypeError(f"{text!r} is not allowed: it must be a number > 0")
    return value


def _seed_token(text: str) -> list[int]:
    """``7`` or an inclusive range ``0-9``."""
    allowed = f"a seed in [0, {MAX_SEED}] or a range A-B of them with A <= B"
    a, sep, b = text.partition("-")
    try:
        lo = int(a)
        hi = int(b) if sep else lo
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not allowed: it must be {allowed}") from None
    if not (0 <= lo <= hi <= MAX_SEED):
        raise argparse.ArgumentTypeError(f"{text!r} is not allowed: it must be {allowed}")
    return list(range(lo, hi + 1))


class _HelpFormatter(argparse.ArgumentDefaultsHelpFormatter, argparse.RawDescriptionHelpFormatter):
    pass


def build_parser() -> argparse.ArgumentParser:
    from agents.training import env_ids

    ap = argparse.ArgumentParser(description="Train an SB3 agent on a damper_env env",
                                 formatter_class=_HelpFormatter, epilog=__doc__)
    ap.add_argument("--algo", choices=ALGOS, default="sac", help="the SB3 algorithm")
    ap.add_argument("--env", choices=env_ids(), default=None,
                    help=f"env id to train on; also the key of the hyperparameter YAML entry (None: {DEFAULT_ENV_ID} "
                         f"for the algorithms whose YAML has it, sac; else the 1 ms {ENV_ID})")
    seeds = ap.add_mutually_exclusive_group()
    seeds.add_argument("--seed", type=_int_at_least(0, MAX_SEED), default=0,
                       help="seed of the run (in-process, no Ray)")
    seeds.add_argument("--seeds", nargs="+", type=_seed_token, default=None, metavar="S",
                       help="several seeds, each a Ray task: a range A-B (inclusive), a list, or both (0-4 7 9)")
    ap.add_argument("--ray-address", default=None, metavar="ADDR",
                    help="with --seeds: the Ray cluster to connect to (HEAD:6379, or auto for `ray start` "
                         "on this machine); by default an embedded local Ray instance")
    ap.add_argument("--cpus-per-seed", type=_positive_float, default=1.0, help="with --seeds: CPUs per Ray task")
    ap.add_argument("--total-timesteps", type=_int_at_least(1), default=None,
                    help="training steps (None: the YAML's n_timesteps)")
    ap.add_argument("--n-envs", type=_int_at_least(1), default=None,
                    help="parallel training envs (None: the YAML's n_envs)")
    ap.add_argument("--log-dir", default="logs", help="run folders go to LOG_DIR/ALGO/")
    ap.add_argument("--env-kwargs", nargs="*", default=[], metavar="K=V",
                    help="env arguments, on top of the YAML's env_kwargs")
    ap.add_argument("--conf-file", default=None, metavar="PATH",
                    help="the YAML of hyperparameters (rl-zoo format, one entry per env id) instead of "
                         "agents/hyperparams/ALGO.yml, e.g. agents/hyperparams/sac_envelope_asymmetric.yml")
    ap.add_argument("--hyperparams", nargs="*", default=[], metavar="K=V",
                    help="hyperparameters, on top of the YAML's")
    ap.add_argument("--device", default="cpu", help="torch device (cpu: the nets are small)")
    ap.add_argument("--eval-freq", type=_int_at_least(1), default=None,
                    help="timesteps between evaluations (None: a twentieth of the budget, 20000 for the 1 ms env's 400k)")
    ap.add_argument("--eval-episodes", type=_int_at_least(1), default=8, help="episodes per evaluation")
    ap.add_argument("--checkpoint-freq", type=_int_at_least(1), default=None,
                    help="timesteps between checkpoints (None: a tenth of the budget)")
    ap.add_argument("--vec-env", choices=("native", "dummy"), default="native",
                    help="native: batched physics (SB3VecEnv, SB3CycleVecEnv); dummy: make_vec_env of single envs")
    ap.add_argument("--threads", type=_int_at_least(1), default=1, help="torch threads (1 is fastest for small nets)")
    ap.add_argument("--no-progress", action="store_true", help="disable the progress bar")
    return ap


def run_kwargs(args, argv) -> dict:
    """The keyword arguments of ``agents.training.train_one`` (all but the seed) from the flags."""
    return dict(algo=args.algo, env_id=args.env, total_timesteps=args.total_timesteps, n_envs=args.n_envs,
                log_dir=args.log_dir, env_kwargs=parse_kv(args.env_kwargs, "--env-kwargs"),
                hyperparams=parse_kv(args.hyperparams, "--hyperparams"), device=args.device,
                eval_freq=args.eval_freq, eval_episodes=args.eval_episodes,
                checkpoint_freq=args.checkpoint_freq, vec_env=args.vec_env, threads=args.threads,
                progress=not args.no_progress, conf_file=args.conf_file,
                command=[sys.argv[0], *argv] if argv is not None else list(sys.argv))


def train_single(seed: int, kwargs: dict):
    """One seed in process; Ctrl-C (after the model is saved) exits 130."""
    from agents import training

    try:
        return training.train_one(seed=seed, **kwargs)
    except KeyboardInterrupt:
        raise SystemExit(130) from None


def train_seeds(ap, args, kwargs: dict) -> dict:
    """Every seed of ``--seeds`` as a Ray task; the summary. A seed given twice is refused."""
    from agents import training

    seeds = [s for token in args.seeds for s in token]
    dup = sorted({s for s in seeds if seeds.count(s) > 1})
    if dup:
        ap.error(f"--seeds: seed {dup[0]} is given more than once")
    return training.train_many(seeds, address=args.ray_address, cpus_per_seed=args.cpus_per_seed, **kwargs)


def exit_for(summary: dict) -> None:
    """Exit 130 if a seed was interrupted, 1 if one failed."""
    statuses = {e["status"] for e in summary["seeds"]}
    if "interrupted" in statuses:
        raise SystemExit(130)
    if "failed" in statuses:
        raise SystemExit(1)


def main(argv=None):
    """A single run returns its run folder; ``--seeds`` returns the summary dict (or exits 1 / 130)."""
    from agents.training import default_env_for

    ap = build_parser()
    args = ap.parse_args(argv)
    if args.seeds is None and args.ray_address is not None:
        ap.error("--ray-address goes with --seeds (a single --seed runs in-process)")
    try:
        if args.env is None:
            args.env = default_env_for(args.algo, args.conf_file)
        kwargs = run_kwargs(args, argv)
        if args.seeds is None:
            return train_single(args.seed, kwargs)
        summary = train_seeds(ap, args, kwargs)
    except ConfigError as err:
        raise SystemExit(f"error: {err}") from None
    exit_for(summary)
    return summary


if __name__ == "__main__":
    main()
