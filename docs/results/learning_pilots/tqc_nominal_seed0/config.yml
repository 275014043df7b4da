algo: tqc
env_id: damper_env/SemiActiveDamperCycle-v0
seed: 0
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
  top_quantiles_to_drop_per_net: 2
  policy_kwargs: dict(net_arch=[64, 64], n_quantiles=25, n_critics=2)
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
  sb3_contrib: 2.9.0
started: 20261218-033837
command:
- train.py
- --algo
- tqc
- --seed
- '0'
- --log-dir
- /work/scratch/s33/logs_tqc
- --no-progress
- --threads
- '1'
git:
  commit: a040f49c1519b28a5e96d66ce0af570bfcdac27c
  dirty: true
timesteps_planned: 40000
eval_freq: 2000
checkpoint_freq: 4000
passive_eval_return: -120.42446899414062
wall_time_s: 2690.8
timesteps_done: 40000
interrupted: false
final_eval_return: -75.44281005859375
