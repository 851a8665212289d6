# Ablation: ddqn_best plus a training-only cost of 0.5 on each lane change started that MOBIL's safety
# criterion (3) would refuse, or after which the ego would brake harder than b_safe behind its new
# leader. ddqn_best's collisions are mostly side impacts of such lane changes; the cost teaches the
# agent to avoid them, while at test time nothing refuses or changes its choice (not a shield).
base: ddqn_best_v2.yaml
name: ddqn_best_unsafe_lane_change_cost
env:
  overrides:
    reward:
      unsafe_lane_change_cost: 0.5
