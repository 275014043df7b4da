# rl-baselines3-zoo format. On-policy: more samples, cheaper updates; gSDE exploration
# (smooth in time) as for SAC.
# env_kwargs: half of the training episodes are drawn near the first-pair resonance
# (22.75-24.25 Hz, see SemiActiveDamperEnv), where the band peak of every damper lies; a
# uniform draw over 22-29 Hz gives that 1.5 Hz window a fifth of the episodes, and agents
# then cut the off-peak response but not the peak (README, Results: variants).
damper_env/SemiActiveDamper-v0:
  env_kwargs:
    resonance_fraction: 0.5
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
