# The leader swerves out of the lane and reveals a slower or stopped car ahead
# (UN R157 4.5 "cut-out"). Keys: env/scenarios.py.
family: cut_out
description: the leader leaves the lane in front of a slower or stopped car
duration_s: 20.0
parameters:
  ego_speed_mps: [15.0, 30.0]
  side: {choices: [left, right]}
  leader_gap_m: [15.0, 40.0]
  cut_out_at_s: [1.0, 3.0]
  lateral_duration_s: [1.0, 3.0]
  obstacle_speed_mps: {choices: [0.0, 0.0, 5.0, 10.0]}
  obstacle_beyond_leader_m: [10.0, 50.0]   # its rear ahead of the leader's front when the leader moves out
  follower_time_gap_s: [2.0, 3.0]    # an IDM car behind the ego in its lane, this far behind
criteria:
  min_ttc_s: null                          # the reveal sets it: reported only
  min_gap_m: 2.0
  max_lane_changes: 2                # comfort: one lane change every 10 s of the sample at most
