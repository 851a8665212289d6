# Ablation: ddqn_best plus the training-only unsafe-lane-change cost at 0.1 (as large as ddqn_best's
# general lane-change cost, so an unsafe lane change costs twice a safe one).
base: ddqn_best_v2.yaml
name: ddqn_best_unsafe_lane_change_cost_0.1
env:
  overrides:
    reward:
      unsafe_lane_change_cost: 0.1
