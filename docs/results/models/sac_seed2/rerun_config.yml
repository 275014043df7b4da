algo: sac
env_id: damper_env/SemiActiveDamperCycle-v0
seed: 2
total_timesteps: 40000
n_envs: 1
vec_env: native
env_kwargs:
  resonance_fraction: 0.5
  stress_weight: 1.0
hyperparams:
  env_kwargs:
    resonance_fraction: 0.5
    stress_weight: 1.0
  n_timesteps: 40000
  policy: MlpPolicy
  n_envs: 1
  learning_rate: 0.001
  buffer_size: 100000
  batch_size: 256
  learning_starts: 1000
  gamma: 0.95
  tau: 0.005
  train_freq: 1
  gradient_steps: 1
  ent_coef: auto
  use_sde: false
  policy_kwargs: dict(net_arch=[64, 64])
device: cpu
torch_threads: 1
versions:
  damper_env: 0.1.0
  stable_baselines3: 2.9.2
  torch: 2.13.0+cpu
  python: 3.11.7
  gymnasium: 1.4.0
  numpy: 2.4.6
  scipy: 1.17.1
  numba: 0.68.1
  ray: 2.58.0
started: 20261215-192051
command:
- train.py
- --algo
- sac
- --seeds
- 0-9
- --cpus-per-seed
- '2'
- --log-dir
- /work/train_logs
- --no-progress
git:
  commit: b2e63d2555791ecf7da20cf973a309a9dd40f112
  dirty: false
passive_eval_return: -112.03841400146484
wall_time_s: 472.3
timesteps_done: 40000
interrupted: false
final_eval_return: -70.91180419921875
