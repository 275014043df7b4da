algo: sac
env_id: damper_env/SemiActiveDamperCycle-v0
seed: 7
total_timesteps: 15000
n_envs: 1
vec_env: native
env_kwargs:
  resonance_fraction: 0.5
  stress_weight: 1.0
  contexts: envelope
  reward_normalization: excitation
  observe_context: true
  feedforward: identify_lookup_low_mu
  reward_blades: max
  residual_scale: 0.03
  residual_gain: true
hyperparams:
  env_kwargs:
    resonance_fraction: 0.5
    stress_weight: 1.0
    contexts: envelope
    reward_normalization: excitation
    observe_context: true
    feedforward: identify_lookup_low_mu
    reward_blades: max
    residual_scale: 0.03
    residual_gain: true
  n_timesteps: 30000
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
started: 20261218-202129
command:
- train.py
- --algo
- sac
- --seeds
- 0-9
- --total-timesteps
- '15000'
- --log-dir
- /work/scratch/s39/runs_low15
- --no-progress
git:
  commit: 859a5cbb342f6b3c40e34b724a8578b878d90ac2
  dirty: true
timesteps_planned: 15000
eval_freq: 750
checkpoint_freq: 1500
passive_eval_return: -122.55866526067257
wall_time_s: 136.5
timesteps_done: 15000
interrupted: false
final_eval_return: -71.8656005859375
