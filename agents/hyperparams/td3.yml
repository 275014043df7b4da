# rl-baselines3-zoo format, same budget and critic settings as SAC. TD3 has no gSDE,
# so exploration is Gaussian action noise; it is kept small because noise on the
# radial load is itself a broadband force on the platforms (the wedge).
# env_kwargs: half of the training episodes are drawn near the first-pair resonance
# (22.75-24.25 Hz, see SemiActiveDamperEnv), where the band peak of every damper lies; a
# uniform draw over 22-29 Hz gives that 1.5 Hz window a fifth of the episodes, and agents
# then cut the off-peak response but not the peak (README, Results: variants).
damper_env/SemiActiveDamper-v0:
  env_kwargs:
    resonance_fraction: 0.5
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
