# Ablation: the unsafe-lane-change cost at 0.2 with epsilon falling to 0.01 instead of 0.05. At 0.05
# the training episodes of ddqn_best still collide in 18-42 %: random lane changes (2 of the 5
# actions) dominate what the agent sees of lane changes late in training.
base: ddqn_best_unsafe_lane_change_cost_0.2.yaml
name: ddqn_best_unsafe_lane_change_cost_0.2_epsilon_0.01
dqn:
  epsilon_end: 0.01
