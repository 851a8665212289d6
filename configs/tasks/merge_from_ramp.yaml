# The ego enters from the on-ramp and must merge into 2400 cars/h before the acceleration lane ends (or be
# stranded). Keys: src/highway_sumo/config/task.py.
description: the ego on the on-ramp, merging into 2400 cars/h before its lane ends
env: merge_from_ramp
episode_s: 100.0
progress: distance
seeds:
  confirmatory_first: 1250020000
frontier:                   # the route: the acceleration lane owes one lane change to the left
  continuation: idle        # a speed is chosen, then held: merging asks for the traffic's speed
  replan_every_s: 2.0       # a merge's timing matters
  route_lane_change_m: 100.0
  route_room_m: 50.0
# tuned_reference: candidate 0 of 24 (search seed 0) on the 50 development seeds, by python scripts/results/tune_reference.py --task merge_from_ramp --candidates 24 --seed 0 --quick-episodes 10 --finalists 6 --episodes 50 --out docs/results/benchmark/tuning/merge_from_ramp
tuned_reference: {}
