algo: sac
env_id: damper_env/SemiActiveDamperCycle-v0
seed: 0
total_timesteps: 80000
n_envs: 1
vec_env: native
env_kwargs:
  resonance_fraction: 0.5
  stress_weight: 1.0
  contexts: null
  reward_normalization: null
  observe_context: false
  reward_blades: max
hyperparams:
  env_kwargs:
    resonance_fraction: 0.5
    stress_weight: 1.0
    contexts: envelope
    reward_normalization: excitation
    observe_context: true
  n_timesteps: 60000
  policy: MlpPolicy
  n_envs: 1
  learning_rate: lin_1e-3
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
  sb3_contrib: 2.9.0
started: 20261218-023959
command:
- train.py
- --algo
- sac
- --seed
- '0'
- --total-timesteps
- '80000'
- --hyperparams
- policy='MlpPolicy'
- policy_kwargs='dict(net_arch=[64, 64])'
- learning_rate='lin_1e-3'
- --env-kwargs
- contexts=None
- observe_context=false
- reward_normalization=None
- reward_blades=max
- --log-dir
- /work/scratch/s33/logs_maxlong
- --no-progress
- --threads
- '1'
git:
  commit: 5e9f10d3c50ea68af22cbd8bb8a82f82eccf56d4
  dirty: false
timesteps_planned: 80000
eval_freq: 4000
checkpoint_freq: 8000
passive_eval_return: -157.42686462402344
wall_time_s: 1682.4
timesteps_done: 80000
interrupted: false
final_eval_return: -97.61770629882812
