# The paper scenario (Liao et al., sections II and III.D), the environment's default.
# Every key is documented in src/highway_sumo/config/; a test keeps this file equal to those defaults.
sumo:
  backend: libsumo          # or traci: a SUMO program per env, several envs in one process
road:
  lanes: 3
  length_m: 5000.0          # not reached in 100 s at 40 m/s: episodes end by collision or time
  lane_width_m: 4.0
  speed_limit_mps: 50.0     # above every desired speed, so IDM's v0 rules
  destination_m: null       # null = 50 m before the end of the road
simulation:
  step_s: 0.05              # 20 Hz
  policy_period_s: 1.0      # 1 Hz meta-actions
  episode_s: 100.0
  lane_change_duration_s: 1.0
vehicle:
  length_m: 5.0
  width_m: 2.0
idm:                        # eq. (1)-(2)
  a_max: 6.0
  b: 5.0
  emergency_decel: 9.0
  time_headway_s: 1.5
  d0_m: 10.0                # centre to centre, as highway-env: 5 m bumper to bumper (SUMO minGap)
  d0_centre_to_centre: true
  delta: 4.0
mobil:                      # eq. (3)-(4)
  model: mobil
  politeness: 0.001
  b_safe: 2.0
  a_threshold: 0.2
  decision_period_s: 1.0    # LANE_CHANGE_DELAY
  decision_slots: 4
traffic:
  source: idm_mobil         # or fcd: replay the cars of replay_fcd exactly (log replay)
  replay_fcd: null
  placement: highway_env    # highway-env's Vehicle.create_random; or per_lane (vehicles_per_lane, gaps)
  vehicles: 30              # section III.D: 30 surrounding vehicles
  density: 1.0              # highway-env vehicles_density
  spacing_base_m: 12.0      # offset (12 + 1.0 v) exp(-5/40 lanes) / density U(0.9, 1.1)
  spacing_per_speed_s: 1.0
  spacing_jitter: [0.9, 1.1]
  vehicles_per_lane: null   # placement per_lane only
  initial_speed_mps: [20.0, 23.0]
  desired_speed_mps: null   # null = each car keeps its initial speed as IDM v0
  first_gap_m: [20.0, 50.0] # placement per_lane only
  gap_m: [20.0, 50.0]       # placement per_lane only
ego:
  driver: agent             # or reference: IDM + MOBIL drive the ego
  initial_speed_mps: [23.0, 25.0]
  max_speed_mps: 40.0
  start_lane: null          # null = middle lane
  start_position_m: 50.0
  preferred_lane: 0         # L = 1 on the rightmost lane
  target_speeds_mps: [10.0, 15.0, 20.0, 25.0, 30.0, 35.0, 40.0]
  speed_time_constant_s: 0.6
  accel_limit: 5.0          # eq. (21): the comfort bound of the P control
  max_braking_mps2: 9.0     # the car's emergency braking, for the lower level's safety functions (beyond the paper)
observation:
  type: kinematics          # or occupancy_grid, time_to_collision (highway-env's)
  vehicles: 5
  features: [presence, x, y, vx, vy]
  perception_m: 200.0
  x_scale_m: 100.0
  v_scale_mps: 20.0
  absolute_differences: false
action:
  type: meta                # the five meta-actions; or continuous, discrete (highway-env's)
reward:                     # eq. (27)
  collision_weight: 1.0
  speed_weight: 0.1
  lane_weight: 0.4
  normalise: true
  credit_remaining_on_arrival: true
