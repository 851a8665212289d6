# The reference model (IDM + MOBIL) with the ego's own parameters, tuned on the development seeds
# by scripts/results/tune_reference.py (candidate 33 of 40, search seed 0; docs/results/tuned_reference/).
# Null keeps the traffic's value. Keys: reference_driver in src/highway_sumo/config/env.py.
reference_driver:
  desired_speed_mps: 38.16
  time_headway_s: 0.9
  min_gap_m: 6.25
  a_max: 5.05
  b: 5.2
  politeness: 0.16
  a_threshold: 0.48
  b_safe: 1.68
