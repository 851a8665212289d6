# Random traffic (the paper's placement) whose drivers want different speeds: fast cars come from
# behind, slow ones block a lane. Keys: env/scenarios.py.
family: mixed_speeds
description: paper traffic whose drivers want different speeds
duration_s: 40.0
parameters:
  density: [0.8, 1.5]
  slowest_desired_mps: [14.0, 20.0]
  fastest_desired_mps: [26.0, 34.0]
criteria:
  min_ttc_s: 1.0
  min_gap_m: 2.0
  max_lane_changes: 4                # comfort: one lane change every 10 s of the sample at most
