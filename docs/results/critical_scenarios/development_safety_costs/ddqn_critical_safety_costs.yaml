# Lever (critical scenarios, development): the unsafe-cost-1 row plus two training-only costs on the
# measures the scenarios judge: the braking a lane change forces on the new follower beyond 3 m/s2
# (sim/safety.py's measure, 2 per m/s2 once: a 9 m/s2 swerve costs 12, more than braking to a stop
# behind a stopping leader loses in speed reward over a scenario), and a time to collision with the
# leader under 3 s (up to 0.5 a step), which the headway term (a time gap under 1.5 s) misses when a
# leader brakes hard from a long gap.
base: ddqn_critical
name: ddqn_critical_safety_costs
env:
  overrides:
    reward:
      follower_headway_weight: 0.5
      unsafe_lane_change_cost: 1.0
      forced_braking_weight: 2.0
      ttc_weight: 0.5
      ttc_threshold_s: 3.0
