# A broken-down car stands in the ego's lane (Euro NCAP CCRs, the stationary target). Keys: env/scenarios.py.
family: stopped_vehicle
description: a stopped car in the ego's lane ahead
duration_s: 20.0
parameters:
  ego_speed_mps: [15.0, 30.0]
  distance_m: [60.0, 200.0]      # bumper gap at the start
  neighbours: {choices: [0, 2]}
  follower_time_gap_s: [2.0, 3.0]    # an IDM car behind the ego in its lane, this far behind
criteria:
  min_ttc_s: 1.0
  min_gap_m: 2.0
  max_lane_changes: 2                # comfort: one lane change every 10 s of the sample at most
