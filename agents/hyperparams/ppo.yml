# rl-baselines3-zoo format. On-policy: more samples, cheaper updates.
damper_env/SemiActiveDamper-v0:
  n_timesteps: 600000
  policy: 'MlpPolicy'
  n_envs: 8
  n_steps: 1000
  batch_size: 250
  n_epochs: 10
  learning_rate: !!float 3e-4
  gamma: 0.99
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  policy_kwargs: "dict(log_std_init=-1.0, net_arch=[64, 64])"
