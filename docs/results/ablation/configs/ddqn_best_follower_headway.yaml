# Ablation: ddqn_best v1 (no lane-change cost) plus a headway term for the follower behind the ego
# (training only), 1000 episodes: most of v1's test collisions are rear-end impacts in the step of
# a lane change.
base: ddqn_best_v1.yaml
name: ddqn_best_follower_headway
env:
  overrides:
    reward:
      follower_headway_weight: 0.5
training:
  episodes: 1000
