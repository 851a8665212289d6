# An on-ramp merge (registered as HighwaySumo-merge-v0; highway-env's merge-v0 on SUMO): the ego drives
# the main road past an on-ramp whose cars merge in from an acceleration lane (sim/road/merge.py).
# The traffic is SUMO's: flows, inserted by SUMO, changing lanes by LC2013 (sim/flow_traffic.py).
# Every other key is paper.yaml's.
road:
  network: merge            # main_in (3 lanes) -> merge (3 + the acceleration lane) -> main_out; ramp -> merge
  length_m: 2500.0
  junction_at_m: 600.0      # the ramp joins here
  auxiliary_lane_m: 250.0   # the acceleration lane
  ramp_length_m: 300.0
traffic:
  source: flows
  warmup_s: 60.0
  initial_speed_mps: [20.0, 23.0]   # the flows' desired speeds
  flows:
    - {route: [main_in, merge, main_out], vehicles_per_hour: 2400, depart_lane: random}
    - {route: [ramp, merge, main_out], vehicles_per_hour: 400}
