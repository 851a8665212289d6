# Lever 1 on merge_from_ramp: ddqn_best_merge_from_ramp (docs/results/networks/) with MOBIL's safety criterion in
# its lower level (ego.lane_change_safety: mobil, b_safe 2 m/s2, as the reference's ego): a merge that would make
# the new follower brake harder acts as IDLE and is masked. ddqn_best_merge_from_ramp forced the cars behind its
# merge to brake at up to 9 m/s2 in 37 of 50 development episodes (docs/results/learned/README.md).
#   highway-sumo train --config docs/results/learned/ddqn_best_merge_from_ramp_mobil.yaml --task merge_from_ramp \
#       --seed 0 --out runs/learned/ddqn_best_merge_from_ramp_mobil_seed0
base: ../networks/ddqn_best_merge_from_ramp.yaml
name: ddqn_best_merge_from_ramp_mobil
env:
  config: merge_from_ramp
  overrides:
    observation:
      layout: lanes
      features: [presence, x, y, vx, vy, gap, closing_rate, lane_end]
    ego:
      lane_change_safety: mobil
