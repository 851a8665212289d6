# The on-ramp merge with the ego on the ramp (registered as HighwaySumo-merge-ramp-v0): it must move
# from the acceleration lane into the main road's traffic before the lane ends, or it is stranded.
# Every other key is merge.yaml's.
road:
  network: merge
  length_m: 2500.0
  junction_at_m: 600.0
  auxiliary_lane_m: 250.0
  ramp_length_m: 300.0
  ego_route: [ramp, merge, main_out]
traffic:
  source: flows
  warmup_s: 60.0
  initial_speed_mps: [20.0, 23.0]
  flows:
    - {route: [main_in, merge, main_out], vehicles_per_hour: 2400, depart_lane: random}
    - {route: [ramp, merge, main_out], vehicles_per_hour: 400}
