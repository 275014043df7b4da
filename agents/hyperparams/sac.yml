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
# weighed alike).
# Since issue 18 the default trains across the operating envelope: contexts = envelope draws
# the excitation level (30-200 N/m), mu (0.25-0.6) and the contact stiffness (0.5e8-2e8 N/m)
# at every reset; reward_normalization = excitation divides the tip and stress terms by
# (level / 120 N/m)^2, so each level counts alike (the evaluation's metric is a ratio per
# context). The actor (the controller) does not see the context: observe_context = true
# appends it to the observation for the critic only (the asymmetric critic; agents/asymmetric.py).
# The action is a residual on the identifying table (feedforward = identify_lookup_low_mu: the
# nominal table for 8 decisions, then the library table nearest the context estimated from their
# response, its library at mu 0.25-0.6 and k = 0.5e8, 1e8 and 2e8 N/m, damper_env/envs/feedforward.py),
# bounded by
# residual_scale = 0.03 (at most 0.36 kN on each load term) times the table's gain
# (residual_gain = true: the residual's loads scale with the level, as the table's).
# ResidualMlpPolicy (agents/residual.py) starts at the zero residual, so the untrained policy
# plays the table exactly, and trains the critic alone for the first 5000 gradient steps;
# target_entropy -20 and reward_blades = max (the larger blade's tip and stress). Over 10 seeds
# it meets issue 18's per-context bar on the evaluation grid and at 48 held-out contexts
# (README, Across the operating envelope), but the credit is the table's: the learned residual
# is 0.1-3.1 points above the table alone at the nominal point and the interpolation contexts
# (benchmarks/bounded_residual.py). 30k decisions: the same run at 60k (session 36's
# configuration, docs/results/models_identify_rs03) took 881 s alone, over issue 18's 10 minutes,
# and its evaluation return did not move from 30k to 60k decisions (each seed within 4 %). At 15k
# (the session-38 default's first half, docs/results/models_envelope_identify_dense_15k) it fails
# issue 18's held-out bar at 3 of 48 contexts; this configuration's first half passes them, but its
# seeds move by up to 4 points from the 30k run's (README, Performance: Training).
# Variants (documented in the README):
#   the envelope default before the identifying table (asymmetric critic on the bare action, 60k
#   decisions, 10 seeds in docs/results/models_envelope), its YAML kept as it was:
#     python train.py --algo sac --conf-file agents/hyperparams/sac_envelope_asymmetric.yml
#   the nominal-only run (the default before issue 18, 40k decisions, 10 seeds: band-peak tip
#   IQM -27.6 % at the nominal point; docs/results/models):
#     python train.py --algo sac --conf-file agents/hyperparams/sac_envelope_asymmetric.yml \
#       --total-timesteps 40000 --hyperparams policy="'MlpPolicy'" policy_kwargs="'dict(net_arch=[64, 64])'" \
#       --env-kwargs contexts=None observe_context=false reward_normalization=None
#   the session-36 default (identify_lookup, its smaller library, the residual not scaled; 10 seeds
#   in docs/results/models_envelope_identify), its YAML kept as it was:
#     python train.py --algo sac --conf-file agents/hyperparams/sac_identify.yml
#   that configuration at 60k decisions (docs/results/models_identify_rs03):
#     python train.py --algo sac --conf-file agents/hyperparams/sac_identify.yml --total-timesteps 60000
#   the session-37 default (identify_lookup_mu_k, its library at k = 1e8 and 0.5e8 N/m only; 10
#   seeds in docs/results/models_envelope_identify_mu_k), its YAML kept as it was:
#     python train.py --algo sac --conf-file agents/hyperparams/sac_identify_mu_k.yml
#   the session-38 default (identify_lookup_dense, its library without the mu 0.25 tables; 10 seeds
#   in docs/results/models_envelope_identify_dense), its YAML kept as it was:
#     python train.py --algo sac --conf-file agents/hyperparams/sac_identify_dense.yml
damper_env/SemiActiveDamperCycle-v0:
  env_kwargs:
    resonance_fraction: 0.5
    stress_weight: 1.0
    contexts: envelope
    reward_normalization: excitation
    observe_context: true
    feedforward: identify_lookup_low_mu
    reward_blades: max
    residual_scale: 0.03
    residual_gain: true
  n_timesteps: 30000
  policy: 'ResidualMlpPolicy'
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
  policy_kwargs: "dict(initial_std=0.02, actor_delay=5000, actor_hidden_dims=4, net_arch=[64, 64])"
  target_entropy: -20.0
