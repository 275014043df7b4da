algo: sac
env_id: damper_env/SemiActiveDamperCycle-v0
seed: 4
total_timesteps: 60000
n_envs: 1
vec_env: native
env_kwargs:
  resonance_fraction: 0.5
  stress_weight: 1.0
  contexts: envelope
  reward_normalization: excitation
  observe_context: true
  feedforward: identify_lookup
  reward_blades: max
  residual_scale: 0.03
hyperparams:
  env_kwargs:
    resonance_fraction: 0.5
    stress_weight: 1.0
    contexts: envelope
    reward_normalization: excitation
    observe_context: true
  n_timesteps: 60000
  policy: ResidualMlpPolicy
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
  policy_kwargs: dict(initial_std=0.02, actor_delay=5000, actor_hidden_dims=4, net_arch=[64,
    64])
  target_entropy: -20.0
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
started: 20261218-095536
command:
- train.py
- --algo
- sac
- --seed
- '4'
- --hyperparams
- policy='ResidualMlpPolicy'
- policy_kwargs='dict(initial_std=0.02, actor_delay=5000, actor_hidden_dims=4, net_arch=[64,
  64])'
- target_entropy=-20.0
- --env-kwargs
- feedforward=identify_lookup
- reward_blades=max
- residual_scale=0.03
- --log-dir
- /work/scratch/s35/rs03b_seed4
- --no-progress
- --threads
- '1'
git:
  commit: ddf6f71a5da3ef7ed7cd7e14e23d98ffff568a85
  dirty: true
timesteps_planned: 60000
eval_freq: 3000
checkpoint_freq: 6000
passive_eval_return: -286.7933004498482
wall_time_s: 733.7
timesteps_done: 60000
interrupted: false
final_eval_return: -158.3349609375
