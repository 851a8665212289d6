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
