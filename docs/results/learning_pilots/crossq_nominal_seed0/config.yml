algo: crossq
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
  train_freq: 1
  gradient_steps: 1
  ent_coef: auto
  policy_delay: 3
  policy_kwargs: dict(net_arch=dict(pi=[64, 64], qf=[256, 256]))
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
started: 20261218-001545
command:
- train.py
- --algo
- crossq
- --seed
- '0'
- --log-dir
- /work/scratch/s32/logs_crossq
- --no-progress
- --threads
- '1'
git:
  commit: 64bc562484eb1e28d3e197bd2fb95cb3535e3e0c
  dirty: true
timesteps_planned: 40000
eval_freq: 2000
checkpoint_freq: 4000
passive_eval_return: -120.42446899414062
wall_time_s: 2174.2
timesteps_done: 40000
interrupted: false
final_eval_return: -77.97381591796875
