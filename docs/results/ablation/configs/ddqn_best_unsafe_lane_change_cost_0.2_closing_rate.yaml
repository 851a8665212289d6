# Ablation: the unsafe-lane-change cost at 0.2 plus the closing_rate feature (1 / time to collision
# with each observed car, 1 while it is alongside). The cost tells the agent afterwards that a lane
# change was unsafe; the feature lets it see beforehand how hard a cut-in in front of the next lane's
# follower would be (the observation has its gap and speed, not their ratio).
base: ddqn_best_unsafe_lane_change_cost_0.2.yaml
name: ddqn_best_unsafe_lane_change_cost_0.2_closing_rate
env:
  overrides:
    observation:
      features: [presence, x, y, vx, vy, gap, closing_rate]
