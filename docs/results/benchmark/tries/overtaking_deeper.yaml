# Try 1 on the flat overtaking task: is the planner the limit? The same task, its frontier planner searching
# twice as far ahead (20 s) and at six lane-change times. Keys: src/highway_sumo/config/task.py.
description: overtaking with a deeper frontier search (20 s, lane changes at 0-15 s)
env: paper
env_overrides:
  traffic.vehicles: 15
  traffic.density: 0.6
  traffic.desired_speed_mps: [20.0, 35.0]
  traffic.start_at_desired_speed: true
frontier:
  horizon_s: 20.0
  lane_change_times_s: [0.0, 3.0, 6.0, 9.0, 12.0, 15.0]
tuned_reference: {}
