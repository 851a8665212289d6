# The exit 600 m ahead, reached from the deceleration lane on the right across 2000 through cars/h; missing
# it strands the ego. Progress: the mean speed of the way to the off-ramp. Keys: src/highway_sumo/config/task.py.
description: reach the off-ramp across three lanes of 2000 cars/h; progress the speed of the way there
env: exit
episode_s: 100.0
progress: route_speed
seeds:
  confirmatory_first: 1250030000
frontier:                   # the route: two or three lane changes to the right, ten seconds apart at the most
  horizon_s: 16.0
  lane_change_times_s: [0.0, 4.0, 8.0]
  repeat_lane_change: true
  route_lane_change_m: 200.0
  route_room_m: 250.0
# tuned_reference: candidate 0 of 24 (search seed 0) on the 50 development seeds, by python scripts/results/tune_reference.py --task exit --candidates 24 --seed 0 --quick-episodes 10 --finalists 6 --episodes 50 --out docs/results/benchmark/tuning/exit
tuned_reference: {}
