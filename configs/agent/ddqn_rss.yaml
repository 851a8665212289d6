# Learned tactics on the safety layer, the product driver: ddqn_best's agent chooses the meta-actions, and
# the lower level keeps RSS's safe distance with UN R157's numbers (braking up to ego.max_braking_mps2
# between decisions when a leader brakes or cuts in), never closes on a slower car in the next lane
# faster than it could shed before reaching it (a cut-in stays avoidable), refuses a lane change that
# would make the new follower brake harder than 3 m/s2 or break RSS's distance either way, and lets no
# lane change start within 10 s of the last. Trained with the layer in the loop. No headway cost: the
# layer keeps the distance safety needs, and IDM's 1.5 s comfort gap is not a safety bound
# (docs/results/driver/: the development rounds and the confirmatory run).
base: ddqn_best.yaml
name: ddqn_rss
env:
  overrides:
    reward:
      headway_weight: 0.0
    ego:
      longitudinal_safety: rss
      lane_change_safety: mobil_and_rss
      lane_change_interval_s: 10.0
    safety_layer:
      cut_in_caution: true
