# The ring road (registered as HighwaySumo-ring-v0): 22 cars on a 260 m single-lane ring, the classic test of
# string stability (Sugiyama et al. 2008; Stern et al. 2018; Flow's ring benchmark, Wu et al.). The traffic
# drives by IDM with Flow's ring parameters and a little acceleration noise (sim/ring_traffic.py): from a
# uniform start, stop-and-go waves form within a few minutes. Every car, the ego too, drives as the traffic
# does for warmup_s; then the ego's driver takes over for episode_s: the agent (the default), or
# ego.driver human (the all-human ring) or follower_stopper (Stern et al.'s rule; follower_stopper below).
# Every other key is paper.yaml's.
road:
  network: ring
  lanes: 1
  length_m: 260.0
  speed_limit_mps: 30.0
simulation:
  step_s: 0.1               # Flow's ring step
  policy_period_s: 1.0
  episode_s: 300.0
vehicle:
  length_m: 5.0
idm:                        # Flow's IDMController on the ring
  a_max: 1.0
  b: 1.5
  time_headway_s: 1.0
  d0_m: 2.0
  d0_centre_to_centre: false
  delta: 4.0
traffic:
  source: ring
  vehicles: 21              # and the ego: 22 cars
  initial_speed_mps: [0.0, 0.0]
  accel_noise_mps2: 0.2     # Flow's noise
  warmup_s: 400.0           # the waves have formed by then (about 300 s from a uniform start)
ego:
  initial_speed_mps: [0.0, 0.0]
  max_speed_mps: 12.0        # the controlled car's top speed (the humans' IDM v0 is the speed limit)
  start_position_m: 0.0
  target_speeds_mps: [0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0]   # FASTER / SLOWER, 1 m/s apart
  accel_limit: 1.5
  longitudinal_safety: idm  # an ACC under the meta-actions: it never closes in harder than IDM would
follower_stopper:
  desired_speed_mps: 4.0    # tuned on 5 validation seeds (scripts/results/ring_waves.py --tune-follower-stopper)
