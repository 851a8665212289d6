# Ablation: ddqn_best with the unsafe-lane-change cost between the 0.2 (fast, a few collisions) and the
# 0.5 (no collisions, below the reference's progress) of the earlier rounds; all else as ddqn_best.
base: ddqn_best
name: ddqn_best_unsafe_lane_change_cost_0.3
env:
  overrides:
    reward:
      unsafe_lane_change_cost: 0.3
