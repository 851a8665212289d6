# Lever (critical scenarios, development): ddqn_critical + the follower headway term, with the cost
# of a lane change that MOBIL's safety criterion refuses (the new follower would brake harder than
# mobil.b_safe = 2 m/s2) raised from 0.2 to 1.0. Most failed samples are lane changes that make the
# new follower brake harder than 3 m/s2. Training only: the lane change still happens.
base: ddqn_critical
name: ddqn_critical_unsafe_cost_1
env:
  overrides:
    reward:
      follower_headway_weight: 0.5
      unsafe_lane_change_cost: 1.0
