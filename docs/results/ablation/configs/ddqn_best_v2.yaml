# Ablation: the second ddqn_best (docs/results/best_study_v2/, models/best until the closing-rate
# feature): dueling DQN plus the levers of the ablation in docs/results/ablation/. Each key below
# differs from the paper's ddqn.yaml; the README says why. The ablation rows named ddqn_best_* change it.
base: ddqn
name: ddqn_best_v2
env:
  overrides:
    observation:
      layout: lanes            # leader and follower in the left, own and right lanes
      features: [presence, x, y, vx, vy, gap]  # gap: bumper distance, negative alongside (20 m scale)
    reward:
      headway_weight: 0.5      # training only: a time gap under 1.5 s costs up to 0.5 a step
      lane_change_cost: 0.1    # training only: each lane change started costs 0.1 (v1 changed lane ~35 times an episode)
dqn:
  gamma: 0.95                  # the paper's 0.8 sees ~5 s ahead: too short to value not crashing
  double_dqn: true
  mask_actions: true
  batch_size: 128
  buffer_size: 50000
  updates_per_frame: 0.25      # one gradient step every 4 frames (Stable-Baselines3's default train_freq)
  hard_update_period: 100
training:
  episodes: 1000               # the paper's 2000, cut to fit the compute: 3 seeds on 2 cores (~20 min each, 2 at once)
