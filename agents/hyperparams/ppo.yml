# rl-baselines3-zoo format. On-policy: more samples, cheaper updates; gSDE exploration
# (smooth in time) as for SAC.
damper_env/SemiActiveDamper-v0:
  n_timesteps: 800000
  policy: 'MlpPolicy'
  n_envs: 8
  n_steps: 1000
  batch_size: 500
  n_epochs: 10
  learning_rate: !!float 3e-4
  gamma: 0.99
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  use_sde: True
  sde_sample_freq: 4
  policy_kwargs: "dict(log_std_init=-2.0, net_arch=[64, 64])"
