# Lever 3 on merge_from_ramp: lever 1 (ddqn_best_merge_from_ramp_mobil.yaml, MOBIL's safety criterion in the lower
# level) with the follower's time-gap term. Lever 1 failed the judge on 14 of 50 development seeds, 8 of them for a
# bumper gap under 2 m: merging just ahead of a car that MOBIL lets brake 2 m/s2 for it. The term makes a time gap
# of the car behind the ego under 1.5 s cost up to 0.5 a step, as headway_weight does for the car ahead.
#   highway-sumo train --config docs/results/learned/ddqn_best_merge_from_ramp_mobil_follower.yaml \
#       --task merge_from_ramp --seed 0 --out runs/learned/ddqn_best_merge_from_ramp_mobil_follower_seed0
base: ddqn_best_merge_from_ramp_mobil.yaml
name: ddqn_best_merge_from_ramp_mobil_follower
env:
  overrides:
    reward:
      follower_headway_weight: 0.5
