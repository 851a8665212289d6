# Ablation: the first ddqn_best (docs/results/best_study/, models/best until the lane-change cost):
# no lane-change cost, 1500 episodes.
base: ddqn_best_v2.yaml
name: ddqn_best_v1
env:
  overrides:
    reward:
      lane_change_cost: 0.0
training:
  episodes: 1500
