# The default of `python train.py --algo sac` across the operating envelope before the
# identifying table (issue 18's first 10 seeds, docs/results/models_envelope; README, Across the
# operating envelope): agents/hyperparams/sac.yml's per-cycle entry as it was then, kept so that
# the README's pilot commands written on top of it still train what they trained:
#   python train.py --algo sac --conf-file agents/hyperparams/sac_envelope_asymmetric.yml [--env-kwargs ...]
# Its comment, as it was:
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
# appends it to the observation for the critic only, and AsymmetricMlpPolicy's actor drops
# those last 4 entries (agents/asymmetric.py, tested). Single-seed pilots that chose this
# (benchmarks/results_envelope_pilots.json): the same without the asymmetric critic beat the
# passive optimum at 0-2 of 7 contexts (never at the nominal point), at 40k or 70k decisions;
# with it, at 60k decisions, at 5 of 7 (one seed). Over 10 seeds it falls short of issue 18's
# acceptance (README, Across the operating envelope).
# The nominal-only run (the default before issue 18, 40k decisions, 10 seeds: band-peak tip
# IQM -27.6 % at the nominal point) is the variant (today with --conf-file and this file)
#   python train.py --algo sac --total-timesteps 40000 --hyperparams policy="'MlpPolicy'" \
#     policy_kwargs="'dict(net_arch=[64, 64])'" --env-kwargs contexts=None observe_context=false \
#     reward_normalization=None
damper_env/SemiActiveDamperCycle-v0:
  env_kwargs:
    resonance_fraction: 0.5
    stress_weight: 1.0
    contexts: envelope
    reward_normalization: excitation
    observe_context: true
  n_timesteps: 60000
  policy: 'AsymmetricMlpPolicy'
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
  policy_kwargs: "dict(actor_hidden_dims=4, net_arch=[64, 64])"
