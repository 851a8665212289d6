# Ablation: ddqn_best plus the training-only unsafe-lane-change cost at 0.2 instead of 0.5. At 0.5 the
# agent stopped overtaking (1-3 lane changes an episode) and fell below the reference's progress; a
# smaller cost may keep the safe overtakes while still pricing the unsafe ones.
base: ddqn_best_v2.yaml
name: ddqn_best_unsafe_lane_change_cost_0.2
env:
  overrides:
    reward:
      unsafe_lane_change_cost: 0.2
