# Lever 5 on merge_from_ramp: lever 1 (ddqn_best_merge_from_ramp_mobil.yaml: MOBIL's safety criterion in the lower
# level) with IDM's distance in it too (ego.longitudinal_safety: idm: the lower level accelerates no harder than
# IDM would behind the leaders of the lanes the ego occupies, an ACC). Lever 1 failed 8 of its 50 development
# episodes for a gap under 2 m and had one collision: its meta-actions set a speed that the paper's P control
# drives whatever is ahead. tuned_reference drives by IDM, and the frontier planner by IDM's distance; this gives
# the learner the same longitudinal floor, so that what it adds is its decisions.
#   highway-sumo train --config docs/results/learned/ddqn_best_merge_from_ramp_mobil_idm.yaml --task merge_from_ramp \
#       --seed 0 --out runs/learned/ddqn_best_merge_from_ramp_mobil_idm_seed0
base: ddqn_best_merge_from_ramp_mobil.yaml
name: ddqn_best_merge_from_ramp_mobil_idm
env:
  overrides:
    ego:
      longitudinal_safety: idm
