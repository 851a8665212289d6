# A car from an adjacent lane moves in close in front of the ego, slower than it
# (UN R157 4.4 "cut-in"). Keys: env/scenarios.py.
family: cut_in
description: a slower car cuts in close in front of the ego, from either side
duration_s: 20.0
parameters:
  ego_speed_mps: [15.0, 30.0]
  side: {choices: [left, right]}
  cut_in_gap_m: [5.0, 30.0]          # its rear ahead of the ego's front when it starts moving over
  speed_difference_mps: [0.0, 8.0]   # how much slower than the ego it is
  start_s: [1.0, 3.0]
  lateral_duration_s: [1.0, 4.0]     # R157 varies the lateral speed of the cut-in
  follower_time_gap_s: [2.0, 3.0]    # an IDM car behind the ego in its lane, this far behind
criteria:
  min_ttc_s: null                    # set by the cutter, not by the ego: reported only
  min_gap_m: null
  max_lane_changes: 2                # comfort: one lane change every 10 s of the sample at most
