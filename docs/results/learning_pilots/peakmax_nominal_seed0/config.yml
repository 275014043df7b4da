algo: sac
env_id: damper_env/SemiActiveDamperCycle-v0
seed: 0
total_timesteps: 40000
n_envs: 1
vec_env: native
env_kwargs:
  resonance_fraction: 0.9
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
  sb3_contrib: 2.9.0
started: 20261218-030957
command:
- train.py
- --algo
- sac
- --seed
- '0'
- --total-timesteps
- '40000'
- --hyperparams
- policy='MlpPolicy'
- policy_kwargs='dict(net_arch=[64, 64])'
- --env-kwargs
- contexts=None
- observe_context=false
- reward_normalization=None
- reward_blades=max
- resonance_fraction=0.9
- --log-dir
- /work/scratch/s33/logs_peak
- --no-progress
- --threads
- '1'
git:
  commit: 3b6ae0b9d81b5d3d8a59289e0739a04b6ab58cfb
  dirty: true
timesteps_planned: 40000
eval_freq: 2000
checkpoint_freq: 4000
passive_eval_return: -208.84597778320312
wall_time_s: 916.5
timesteps_done: 40000
interrupted: false
final_eval_return: -122.74037170410156
