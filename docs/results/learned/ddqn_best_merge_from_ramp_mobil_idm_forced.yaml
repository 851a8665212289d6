# Lever 6 on merge_from_ramp: lever 5 (ddqn_best_merge_from_ramp_mobil_idm.yaml: MOBIL's safety criterion and IDM's
# distance in the lower level) with the forced-braking term in training. Lever 5 passed the judge in 35 of 50
# development episodes and failed 14 for the braking it forced on a new follower: 3.0-4.3 m/s2 against R157's
# 3 m/s2 (MOBIL's criterion, b_safe 2 m/s2, predicts the follower's braking before the merge; the ego's ACC then
# brakes behind its new leader). Each m/s2 of forced braking above 2 m/s2 (a margin under the bar) costs 5, once,
# where the episode's worst grows (a normalised step earns at most 1).
#   highway-sumo train --config docs/results/learned/ddqn_best_merge_from_ramp_mobil_idm_forced.yaml \
#       --task merge_from_ramp --seed 0 --out runs/learned/ddqn_best_merge_from_ramp_mobil_idm_forced_seed0
base: ddqn_best_merge_from_ramp_mobil_idm.yaml
name: ddqn_best_merge_from_ramp_mobil_idm_forced
env:
  overrides:
    reward:
      forced_braking_weight: 5.0
      forced_braking_threshold_mps2: 2.0
