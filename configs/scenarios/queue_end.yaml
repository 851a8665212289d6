# Every lane is stopped ahead: the tail of a jam; in half the samples it moves off again
# (stop-and-go). Keys: env/scenarios.py.
family: queue_end
description: the end of a queue across all lanes, standing or stop-and-go
duration_s: 20.0
parameters:
  ego_speed_mps: [15.0, 30.0]
  queue_distance_m: [80.0, 200.0]   # bumper gap to the last car of the ego's lane at the start
  cars_per_lane: {choices: [2, 3]}
  queue_spacing_m: [2.0, 4.0]       # bumper gaps inside the queue
  restarts: {choices: [false, true]}
  restart_at_s: [4.0, 10.0]
  restart_speed_mps: [8.0, 15.0]
  follower_time_gap_s: [2.0, 3.0]    # an IDM car behind the ego in its lane, this far behind
criteria:
  min_ttc_s: 1.0
  min_gap_m: 2.0
  max_lane_changes: 2                # comfort: one lane change every 10 s of the sample at most
