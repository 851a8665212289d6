# The rightmost of three lanes ends at 600 m under heavy demand (3600 cars/h): the zipper at the drop slows
# everyone. Keys: src/highway_sumo/config/task.py.
description: the rightmost lane ends at 600 m under 3600 cars/h
env: lane_drop
env_overrides:
  traffic.flows: [{route: [before, after], vehicles_per_hour: 3600, depart_lane: random}]
episode_s: 100.0
progress: distance
seeds:
  confirmatory_first: 1250040000
frontier:                   # the route: off the ending lane well before it ends
  route_lane_change_m: 300.0
  route_room_m: 300.0
# tuned_reference: candidate 0 of 12 (search seed 0) on the 50 development seeds, by python scripts/results/tune_reference.py --task lane_drop --candidates 12 --seed 0 --quick-episodes 10 --finalists 3 --episodes 50 --out docs/results/benchmark/tuning/lane_drop
tuned_reference: {}
