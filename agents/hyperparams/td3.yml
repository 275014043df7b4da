# rl-baselines3-zoo format, same budget and critic settings as SAC. TD3 has no gSDE,
# so exploration is Gaussian action noise; it is kept small because noise on the
# radial load is itself a broadband force on the platforms (the wedge).
damper_env/SemiActiveDamper-v0:
  n_timesteps: 200000
  policy: 'MlpPolicy'
  n_envs: 4
  learning_rate: lin_1e-3
  buffer_size: 200000
  batch_size: 512
  learning_starts: 5000
  gamma: 0.99
  tau: 0.005
  train_freq: 1
  gradient_steps: 1
  noise_type: 'normal'
  noise_std: 0.1
  policy_kwargs: "dict(net_arch=[64, 64])"
