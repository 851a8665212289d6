# The ego follows a slower car; in the lane it may want to overtake in, a faster car comes from behind
# (UN R157 5.2.5: a lane change must not force the approaching vehicle to brake harder than 3 m/s2).
# Keys: env/scenarios.py.
family: fast_approach
description: a fast car approaches from behind in the lane the ego may want
duration_s: 20.0
parameters:
  ego_speed_mps: [18.0, 28.0]
  side: {choices: [left, right]}
  leader_gap_m: [20.0, 45.0]
  leader_slower_mps: [3.0, 8.0]
  approacher_behind_m: [15.0, 80.0]   # its front behind the ego's rear at the start
  approach_faster_mps: [5.0, 15.0]
  follower_time_gap_s: [2.0, 3.0]    # an IDM car behind the ego in its lane, this far behind
criteria:
  min_ttc_s: 1.0
  min_gap_m: 2.0
  max_forced_braking_mps2: 3.0
  max_lane_changes: 2                # comfort: one lane change every 10 s of the sample at most
