# rl-baselines3-zoo format. The 1 ms env (first section): 400k steps, about 11 min alone with
# torch.set_num_threads(1) (an earlier session; 84 min here three at a time beside other jobs).
# gSDE (use_sde) explores with noise that is smooth in time: white action noise on the
# radial load is itself a broadband force on the platforms (the wedge) and made training
# unstable. The learning rate decays linearly to 0 (zoo's "lin_" schedule).
# env_kwargs: half of the training episodes are drawn near the first-pair resonance
# (22.75-24.25 Hz, see SemiActiveDamperEnv), where the band peak of every damper lies; a
# uniform draw over 22-29 Hz gives that 1.5 Hz window a fifth of the episodes, and agents
# then cut the off-peak response but not the peak (README, Results: variants).
damper_env/SemiActiveDamper-v0:
  env_kwargs:
    resonance_fraction: 0.5
  n_timesteps: 400000
  policy: 'MlpPolicy'
  n_envs: 4
  learning_rate: lin_1e-3
  buffer_size: 400000
  batch_size: 512
  learning_starts: 5000
  gamma: 0.99
  tau: 0.005
  train_freq: 1
  gradient_steps: 1
  ent_coef: 'auto'
  use_sde: True
  policy_kwargs: "dict(net_arch=[64, 64])"

# Per-cycle formulation (damper_env/SemiActiveDamperCycle-v0, damper_env/envs/per_cycle.py),
# what `python train.py --algo sac` trains: one decision per excitation cycle sets the load's
# mean and 1x/2x harmonics; 48 decisions per episode. gamma = 0.95 per cycle is a horizon of
# about 20 cycles, the order of the 1 s settling time (the 1 ms env's 0.99 per ms is 2.3
# cycles). stress_weight = 1 adds the root bending stress to the reward (tips and root
# weighed alike). 10 seeds of this default (README, Results): band-peak tip IQM -27.6 %
# [-28.7, -26.5] and root stress IQM -25.4 % against the passive optimum, worst seed -25.1 %;
# 288 s alone on one core (after the module split; 350 s at cdd49e5).
# The tip-only reward (stress_weight 0) gave -27.3 % [-29.2, -24.1] with root stress +7.0 %,
# and at 20k decisions -22.6 % (the weak seeds improve most with the longer run).
# gSDE was no better on one seed, so white noise: here it perturbs a whole cycle's load
# schedule, not single 1 ms samples.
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
  use_sde: False
  policy_kwargs: "dict(net_arch=[64, 64])"
