algo: sac
env_id: damper_env/SemiActiveDamperCycle-v0
seed: 6
total_timesteps: 40000
n_envs: 1
vec_env: native
env_kwargs:
  resonance_fraction: 0.5
  stress_weight: 1.0
  contexts: null
  reward_normalization: null
  observe_context: false
  actuation: brake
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
started: 20261217-183349
command:
- train.py
- --algo
- sac
- --seeds
- 0-9
- --total-timesteps
- '40000'
- --hyperparams
- policy='MlpPolicy'
- policy_kwargs='dict(net_arch=[64, 64])'
- --env-kwargs
- contexts=None
- observe_context=false
- reward_normalization=None
- actuation=brake
- --log-dir
- docs/results/models_brake
- --no-progress
git:
  commit: 331078ba6bfd706d4bb9e08bf2a81bad5de66da3
  dirty: true
timesteps_planned: 40000
eval_freq: 2000
checkpoint_freq: 4000
passive_eval_return: -133.48776245117188
wall_time_s: 1057.6
timesteps_done: 40000
interrupted: false
final_eval_return: -126.56841278076172
