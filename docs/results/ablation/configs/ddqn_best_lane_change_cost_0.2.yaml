# Ablation: ddqn_best with twice its lane-change cost (0.2 per lane change started).
base: ddqn_best_v2.yaml
name: ddqn_best_lane_change_cost_0.2
env:
  overrides:
    reward:
      lane_change_cost: 0.2
