# A highway exit (registered as HighwaySumo-exit-v0; highway-env's exit-v0 on SUMO): the ego's route
# leaves by the off-ramp, reached from a deceleration lane on the right. Reaching the ramp is arrival
# (the remaining steps are credited); staying on a through lane strands the ego at the deceleration
# lane's end, which ends the episode like a collision. Every other key is paper.yaml's.
road:
  network: exit             # approach (3 lanes) -> decel (3 + the deceleration lane) -> main_out; decel -> exit
  length_m: 2500.0
  junction_at_m: 600.0      # the deceleration lane begins here
  auxiliary_lane_m: 250.0
  ramp_length_m: 300.0
  destination_m: 900.0      # along the ego's route: 50 m onto the off-ramp
traffic:
  source: flows
  warmup_s: 60.0
  initial_speed_mps: [20.0, 23.0]
  flows:
    - {route: [approach, decel, main_out], vehicles_per_hour: 2000, depart_lane: random}
    - {route: [approach, decel, exit], vehicles_per_hour: 400, depart_lane: random}
