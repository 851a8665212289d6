# Lever 2 on merge_from_ramp: lever 1 (ddqn_best_merge_from_ramp_mobil.yaml) with ego.lane_change_safety:
# mobil_and_ego: a merge is also refused (acts as IDLE, masked) where the ego itself would brake harder than
# mobil.b_safe behind its new leader. Lever 1 failed the judge on a gap under 2 m in 8 of 50 development episodes.
#   highway-sumo train --config docs/results/learned/ddqn_best_merge_from_ramp_mobil_and_ego.yaml --task merge_from_ramp \
#       --seed 0 --out runs/learned/ddqn_best_merge_from_ramp_mobil_and_ego_seed0
base: ../networks/ddqn_best_merge_from_ramp.yaml
name: ddqn_best_merge_from_ramp_mobil_and_ego
env:
  config: merge_from_ramp
  overrides:
    observation:
      layout: lanes
      features: [presence, x, y, vx, vy, gap, closing_rate, lane_end]
    ego:
      lane_change_safety: mobil_and_ego
