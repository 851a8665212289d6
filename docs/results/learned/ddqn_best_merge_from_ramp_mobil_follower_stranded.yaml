# Lever 4 on merge_from_ramp: lever 3 (ddqn_best_merge_from_ramp_mobil_follower.yaml: MOBIL's safety criterion in the
# lower level, the follower's time-gap term) with a cost for being stranded. Lever 3 moved failures from close gaps
# (8 -> 4) to stranding at the acceleration lane's end (3 -> 5): waiting for a gap MOBIL accepts, it ran out of lane.
# Stranding ends the episode as a collision does, but cost nothing beyond the steps it forfeits, which gamma 0.95
# discounts away; reward.stranded_cost makes the stranding step itself cost 5 (a normalised step earns at most 1).
#   highway-sumo train --config docs/results/learned/ddqn_best_merge_from_ramp_mobil_follower_stranded.yaml \
#       --task merge_from_ramp --seed 0 --out runs/learned/ddqn_best_merge_from_ramp_mobil_follower_stranded_seed0
base: ddqn_best_merge_from_ramp_mobil_follower.yaml
name: ddqn_best_merge_from_ramp_mobil_follower_stranded
env:
  overrides:
    reward:
      stranded_cost: 5.0
