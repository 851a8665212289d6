# Ablation: the paper's dueling DQN (ddqn.yaml: gamma 0.8, 5 nearest cars, 1 update a frame) with
# the lane-change cost of ddqn_best alone, 1000 episodes: the lever by itself.
base: ddqn
name: ddqn_lane_change_cost
env:
  overrides:
    reward:
      lane_change_cost: 0.1
training:
  episodes: 1000
