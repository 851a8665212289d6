# Ablation: ddqn_best plus a cost on starting a lane change (training only): ddqn_best changes lane
# ~35 times an episode and every test collision came within 3 s of a lane change.
base: ../ddqn_best.yaml
name: ddqn_best_lane_change_cost
env:
  overrides:
    reward:
      lane_change_cost: 0.1
training:
  episodes: 1000
