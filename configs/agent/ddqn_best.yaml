# The best DQN-family configuration found (issue 8): dueling DQN plus the levers of the ablation in
# docs/results/ablation/. Each key below differs from the paper's ddqn.yaml; docs/results/ablation/README.md says why.
# Until the closing-rate feature it was docs/results/ablation/configs/ddqn_best_v2.yaml; new since: closing_rate,
# unsafe_lane_change_cost, 2000 episodes instead of 1000, and the model selection (training.validation);
# until the ensemble it was docs/results/ablation/configs/ddqn_best_v3.yaml (model.pt the single best network).
base: ddqn.yaml
name: ddqn_best
env:
  overrides:
    observation:
      layout: lanes            # leader and follower in the left, own and right lanes
      # gap: bumper distance, negative alongside (20 m scale); closing_rate: 1 / time to collision
      # with each observed car (1 while alongside), so a cut-in's severity is seen before it is made
      features: [presence, x, y, vx, vy, gap, closing_rate]
    reward:
      headway_weight: 0.5      # training only: a time gap under 1.5 s costs up to 0.5 a step
      lane_change_cost: 0.1    # training only: each lane change started costs 0.1 (v1 changed lane ~35 times an episode)
      unsafe_lane_change_cost: 0.2  # training only: a lane change MOBIL's safety criterion refuses costs 0.2 more
dqn:
  gamma: 0.95                  # the paper's 0.8 sees ~5 s ahead: too short to value not crashing
  double_dqn: true
  mask_actions: true
  batch_size: 128
  buffer_size: 50000
  updates_per_frame: 0.25      # one gradient step every 4 frames (Stable-Baselines3's default train_freq)
  hard_update_period: 100
training:
  episodes: 2000               # the paper's budget (~21 min a seed here, 3 at once on 2 cores)
  validation:                  # model.pt: of the networks at every 100 episodes, the best on 100 validation seeds
    episodes: 100              # the highest return among those colliding in at most 1 of 100,
    every_episodes: 100
    collision_rate_limit: 0.01
    ensemble: 5                # averaged with the next four of that ranking (their mean Q-values act)
    check_episodes: 100        # then model.pt drives 100 further validation seeds (model_validation.json)
    workers: 2                 # candidates scored in two processes (the same scores as one)
    while_training: true       # and in one process beside training, on the core it leaves idle
