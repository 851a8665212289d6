# The leader in the ego's lane brakes, mildly to an emergency stop, down to a standstill
# (UN R157 4.3 "decelerating lead vehicle"; Euro NCAP CCRb, the braking target). Keys: env/scenarios.py.
family: decelerating_leader
description: the leader in the ego's lane brakes to a standstill
duration_s: 20.0
parameters:
  ego_speed_mps: [15.0, 30.0]     # the leader starts at the ego's speed
  time_gap_s: [1.0, 2.5]          # bumper gap / speed at the start
  brake_at_s: [1.0, 3.0]
  deceleration_mps2: [2.0, 9.0]   # mild to emergency (SUMO's emergencyDecel is 9)
  final_speed_mps: {choices: [0.0]}
  neighbours: {choices: [0, 2]}   # 2: a car in each adjacent lane beside the ego, so a swerve is not free
  follower_time_gap_s: [2.0, 3.0]    # an IDM car behind the ego in its lane, this far behind
criteria:
  min_ttc_s: 1.0
  min_gap_m: 2.0
  max_lane_changes: 2                # comfort: one lane change every 10 s of the sample at most
