# A weaving section: an on-ramp whose auxiliary lane becomes an off-ramp 300 m on (sim/road/weave.py). The
# ramp's cars change left across the main road's cars that change right for the exit, within the one lane;
# the ego drives the main road through it. The traffic is SUMO's: flows, inserted by SUMO, changing lanes by
# LC2013 (sim/flow_traffic.py). Every other key is paper.yaml's.
road:
  network: weave            # main_in (3 lanes) -> weave (3 + the auxiliary lane) -> main_out; ramp -> weave -> exit
  length_m: 2500.0
  junction_at_m: 600.0      # the ramp joins here
  auxiliary_lane_m: 300.0   # the weaving lane, then the exit
  ramp_length_m: 300.0
traffic:
  source: flows
  warmup_s: 60.0
  initial_speed_mps: [20.0, 23.0]   # the flows' desired speeds
  flows:
    - {route: [main_in, weave, main_out], vehicles_per_hour: 2000, depart_lane: random}
    - {route: [main_in, weave, exit], vehicles_per_hour: 300, depart_lane: random}
    - {route: [ramp, weave, main_out], vehicles_per_hour: 400}
