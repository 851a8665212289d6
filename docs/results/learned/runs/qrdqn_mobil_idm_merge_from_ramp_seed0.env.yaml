sumo:
  backend: libsumo
  ssm_output: null
  ssm_thresholds:
  - 3.0
  - 3.0
  - 2.0
  fcd_emissions: false
road:
  network: merge
  net_file: null
  ego_route:
  - ramp
  - merge
  - main_out
  lanes: 3
  length_m: 2500.0
  lane_width_m: 4.0
  speed_limit_mps: 50.0
  destination_m: null
  junction_at_m: 600.0
  auxiliary_lane_m: 250.0
  ramp_length_m: 300.0
  lane_end_margin_m: 5.0
simulation:
  step_s: 0.05
  policy_period_s: 1.0
  episode_s: 100.0
  lane_change_duration_s: 1.0
vehicle:
  length_m: 5.0
  width_m: 2.0
idm:
  a_max: 6.0
  b: 5.0
  emergency_decel: 9.0
  time_headway_s: 1.5
  d0_m: 10.0
  d0_centre_to_centre: true
  delta: 4.0
mobil:
  model: mobil
  politeness: 0.001
  b_safe: 2.0
  a_threshold: 0.2
  decision_period_s: 1.0
  decision_slots: 4
  b_safe_mandatory: 4.0
  strategic_lookahead_m: 300.0
  gap_seeking_decel_mps2: 1.0
traffic:
  source: flows
  flows:
  - route:
    - main_in
    - merge
    - main_out
    vehicles_per_hour: 2400.0
    depart_lane: random
  - route:
    - ramp
    - merge
    - main_out
    vehicles_per_hour: 400.0
    depart_lane: best
  routes_file: null
  warmup_s: 60.0
  accel_noise_mps2: 0.0
  controlled_vehicles: 0
  controlled_share: 0.0
  actors: []
  replay_fcd: null
  placement: highway_env
  vehicles: 30
  density: 1.0
  spacing_base_m: 12.0
  spacing_per_speed_s: 1.0
  spacing_jitter:
  - 0.9
  - 1.1
  safe_start: true
  vehicles_per_lane: null
  initial_speed_mps:
  - 20.0
  - 23.0
  desired_speed_mps: null
  start_at_desired_speed: false
  first_gap_m:
  - 20.0
  - 50.0
  gap_m:
  - 20.0
  - 50.0
ego:
  driver: agent
  initial_speed_mps:
  - 23.0
  - 25.0
  max_speed_mps: 40.0
  start_lane: null
  start_position_m: 50.0
  start_clearance_m: 40.0
  preferred_lane: 0
  target_speeds_mps:
  - 10.0
  - 15.0
  - 20.0
  - 25.0
  - 30.0
  - 35.0
  - 40.0
  speed_time_constant_s: 0.6
  accel_limit: 5.0
  max_braking_mps2: 9.0
  lane_change_safety: mobil
  lane_change_interval_s: 0.0
  longitudinal_safety: idm
competent_driver:
  perception_time_s: 0.4
  reaction_time_s: 0.75
  max_decel_mps2: 7.59
  jerk_mps3: 12.65
  release_decel_mps2: 0.4
  wandering_threshold_m: 0.375
  cut_in_perception_m: 0.72
  hazard_ttc_s: 4.0
  hazard_decel_mps2: 5.0
  cut_in_reaction_ttc_s: null
  cruise_time_headway_s: 2.0
  cruise_min_gap_m: 2.0
  cruise_accel_mps2: 2.0
  cruise_decel_mps2: 2.0
follower_stopper:
  desired_speed_mps: 4.5
  dx0_m:
  - 4.5
  - 5.25
  - 6.0
  decel_mps2:
  - 1.5
  - 1.0
  - 0.5
reference_driver:
  desired_speed_mps: null
  a_max: null
  b: null
  time_headway_s: null
  min_gap_m: null
  politeness: null
  a_threshold: null
  b_safe: null
safety_layer:
  response_time_s: 0.75
  ego_braking_mps2: 7.59
  other_braking_mps2: 9.0
  min_gap_m: 2.0
  follower_braking_mps2: 3.0
  cut_in_caution: false
  cut_in_speed_advantage_mps: null
safety_metrics:
  forced_braking_window_s: 3.0
  fault_window_s: 3.0
  jerk_window_s: 0.5
observation:
  type: kinematics
  grid_features:
  - presence
  - vx
  - vy
  - on_road
  grid_size_m:
  - - -27.5
    - 27.5
  - - -27.5
    - 27.5
  grid_step_m:
  - 5.0
  - 5.0
  grid_v_scale_mps: 80.0
  ttc_horizon_s: 10.0
  layout: lanes
  vehicles: 5
  features:
  - presence
  - x
  - y
  - vx
  - vy
  - gap
  - closing_rate
  - lane_end
  perception_m: 200.0
  x_scale_m: 100.0
  v_scale_mps: 20.0
  gap_scale_m: 20.0
  closing_rate_scale_s: 1.0
  lane_end_scale_m: 500.0
  absolute_differences: false
action:
  type: meta
  longitudinal: true
  lateral: false
  acceleration_range_mps2:
  - -5.0
  - 5.0
  actions_per_axis: 3
reward:
  collision_weight: 1.0
  speed_weight: 0.1
  lane_weight: 0.4
  normalise: true
  credit_remaining_on_arrival: true
  headway_weight: 0.5
  headway_threshold_s: 1.5
  follower_headway_weight: 0.0
  lane_change_cost: 0.1
  unsafe_lane_change_cost: 0.2
  ttc_weight: 0.0
  ttc_threshold_s: 3.0
  forced_braking_weight: 0.0
  forced_braking_threshold_mps2: 3.0
  rear_braking_weight: 0.0
  rear_braking_threshold_mps2: 3.0
  stranded_cost: 0.0
  traffic_speed_weight: 0.0
