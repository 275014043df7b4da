# rl-baselines3-zoo format, same budget as SAC.
damper_env/SemiActiveDamper-v0:
  n_timesteps: 200000
  policy: 'MlpPolicy'
  n_envs: 4
  learning_rate: !!float 1e-3
  buffer_size: 200000
  batch_size: 256
  learning_starts: 5000
  gamma: 0.99
  tau: 0.01
  train_freq: 1
  gradient_steps: 1
  noise_type: 'normal'
  noise_std: 0.2
  policy_kwargs: "dict(net_arch=[64, 64])"
