# Ablation: ddqn_best plus a headway term for the follower behind the ego (training only): most
# of ddqn_best's test collisions are rear-end impacts in the step of a lane change.
base: ../ddqn_best.yaml
name: ddqn_best_follower_headway
env:
  overrides:
    reward:
      follower_headway_weight: 0.5
training:
  episodes: 1000
