# TQC (sb3-contrib; pip install -e ".[contrib]"), rl-baselines3-zoo format: a pilot of issue 23
# (its candidate "TQC or CrossQ"), not a default. TQC is SAC with distributional critics: each
# of n_critics nets predicts n_quantiles quantiles of the return, and the target drops the
# top_quantiles_to_drop_per_net largest of each net's, which curbs the critics' overestimation
# (Kuznetsov et al., 2020). Per-cycle env, the nominal-only configuration of SAC's variant
# (40k decisions, the nominal point, the sum reward with stress_weight 1, [64, 64] nets) with
# TQC's own defaults for the quantiles: 2 critics of 25 quantiles, 2 dropped per critic.
damper_env/SemiActiveDamperCycle-v0:
  env_kwargs:
    resonance_fraction: 0.5
    stress_weight: 1.0
  n_timesteps: 40000
  policy: 'MlpPolicy'
  n_envs: 1
  learning_rate: 1.0e-3
  buffer_size: 100000
  batch_size: 256
  learning_starts: 1000
  gamma: 0.95
  tau: 0.005
  train_freq: 1
  gradient_steps: 1
  ent_coef: 'auto'
  top_quantiles_to_drop_per_net: 2
  policy_kwargs: "dict(net_arch=[64, 64], n_quantiles=25, n_critics=2)"
