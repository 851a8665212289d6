# A lane drop (registered as HighwaySumo-lane-drop-v0): the rightmost of three lanes ends at 600 m and
# its cars merge left (SUMO's LC2013). Every other key is paper.yaml's.
road:
  network: lane_drop        # before (3 lanes) -> after (2 lanes)
  length_m: 2500.0
  junction_at_m: 600.0      # where the rightmost lane ends
traffic:
  source: flows
  warmup_s: 60.0
  initial_speed_mps: [20.0, 23.0]
  flows:
    - {route: [before, after], vehicles_per_hour: 2000, depart_lane: random}
