# Ablation: the first bundle (v1: no cost on lane changes as such) plus the training-only cost of 0.5
# on starting an unsafe lane change only. ddqn_best's general lane-change cost also taxes the safe
# overtakes; here only the unsafe ones cost (1000 episodes).
base: ddqn_best_unsafe_lane_change_cost.yaml
name: ddqn_best_v1_unsafe_lane_change_cost
env:
  overrides:
    reward:
      lane_change_cost: 0.0
