# Ablation: ddqn_best_lane_change_safety without the lane-change cost. With the safety check in the
# lower level the cost's job (fewer lane changes beside a car) is done by the check; without it the
# agent may overtake more (1000 episodes, as its base ddqn_best_v2).
base: ddqn_best_lane_change_safety.yaml
name: ddqn_best_safety_no_lane_change_cost
env:
  overrides:
    reward:
      lane_change_cost: 0.0
