experiment:
  name: paper
  methods:
    dqn: ../agent/dqn.yaml
    ddqn: ../agent/ddqn.yaml
  seeds:
  - 0
  - 1
  - 2
  test_episodes: 50
  adaptability:
    traffic:
      vehicles: 40
      density: 1.5
      initial_speed_mps:
      - 17.0
      - 21.0
  parallel_jobs: 2
  reference_curve_episodes: 200
  quick:
    episodes: 20
    seeds:
    - 0
    test_episodes: 3
    episode_s: 15.0
quick: false
seeds:
- 0
- 1
- 2
test_episodes: 50
episodes: 2000
env:
  sumo:
    backend: libsumo
  road:
    lanes: 3
    length_m: 5000.0
    lane_width_m: 4.0
    speed_limit_mps: 50.0
    destination_m: null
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
  traffic:
    source: idm_mobil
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
    lane_change_safety: none
    longitudinal_safety: none
  competent_driver:
    perception_time_s: 0.4
    reaction_time_s: 0.75
    max_decel_mps2: 5.0
    hazard_ttc_s: 4.0
    hazard_decel_mps2: 2.0
  safety_metrics:
    forced_braking_window_s: 3.0
    fault_window_s: 3.0
  observation:
    layout: nearest
    vehicles: 5
    features:
    - presence
    - x
    - y
    - vx
    - vy
    perception_m: 200.0
    x_scale_m: 100.0
    v_scale_mps: 20.0
    gap_scale_m: 20.0
    closing_rate_scale_s: 1.0
    absolute_differences: false
  reward:
    collision_weight: 1.0
    speed_weight: 0.1
    lane_weight: 0.4
    normalise: true
    credit_remaining_on_arrival: true
    headway_weight: 0.0
    headway_threshold_s: 1.5
    follower_headway_weight: 0.0
    lane_change_cost: 0.0
    unsafe_lane_change_cost: 0.0
