# ddqn_best taught to stop: a speed grid down to 0 m/s (SLOWER can bring the ego to a standstill)
# and training on random traffic mixed with sampled critical scenarios (configs/scenarios/; the
# samples' indices are training seeds, never those `highway-sumo scenarios` tests). A candidate
# headline for the critical-scenario bar; see docs/results/critical_scenarios/ for where it stands.
base: ddqn_best.yaml
name: ddqn_critical
env:
  overrides:
    ego:
      target_speeds_mps: [0.0, 5.0, 10.0, 15.0, 20.0, 25.0, 30.0, 35.0, 40.0]
training:
  scenario_mix:
    share: 0.3               # three training episodes in ten are critical scenarios
    scenarios: [decelerating_leader, cut_in, cut_out, stopped_vehicle, fast_approach, queue_end, mixed_speeds]
