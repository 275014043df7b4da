# CrossQ (sb3-contrib; pip install -e ".[contrib]"), rl-baselines3-zoo format: a pilot of
# issues 20 and 23, not a default. CrossQ drops SAC's target networks and normalises the
# critic's inputs by batch renormalisation over the current and next states together, so
# that one gradient step per sample learns as fast as SAC at several (Bhatt et al., 2024).
# Per-cycle env, the nominal-only configuration of SAC's variant (40k decisions, the nominal
# point, the sum reward with stress_weight 1), with CrossQ's own defaults where SAC has none:
# the actor updated every third critic step (policy_delay 3) and a wider critic than the
# actor (CrossQ's default is [256, 256] / [1024, 1024]; [256, 256] here, on one CPU thread).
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
  train_freq: 1
  gradient_steps: 1
  ent_coef: 'auto'
  policy_delay: 3
  policy_kwargs: "dict(net_arch=dict(pi=[64, 64], qf=[256, 256]))"
