# Lever (critical scenarios, development): the safety-costs row without its time-to-collision term,
# to tell which of its two costs did what: only the braking a lane change forces on the new
# follower beyond 3 m/s2 is charged (2 per m/s2, once), as the scenarios measure it.
base: ddqn_critical
name: ddqn_critical_forced_braking_cost
env:
  overrides:
    reward:
      follower_headway_weight: 0.5
      unsafe_lane_change_cost: 1.0
      forced_braking_weight: 2.0
