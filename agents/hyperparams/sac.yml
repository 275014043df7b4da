# rl-baselines3-zoo format. Sized for the default budget: about 12 minutes of wall time
# on a 2-core CPU with torch.set_num_threads(1) (see the README's results section).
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
  ent_coef: 'auto'
  policy_kwargs: "dict(net_arch=[64, 64])"
