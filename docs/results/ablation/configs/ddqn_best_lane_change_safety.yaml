# Ablation: ddqn_best whose lower level refuses a lane change MOBIL's safety criterion (3) refuses
# (ego.lane_change_safety: mobil, beyond the paper). ddqn_best's collisions are mostly side impacts
# of lane changes it starts beside a car; trained with the check, the agent learns what it may do.
base: ddqn_best_v2.yaml
name: ddqn_best_lane_change_safety
env:
  overrides:
    ego:
      lane_change_safety: mobil
