# Learned tactics on the safety layer: ddqn_best's agent chooses the meta-actions, and the lower level
# keeps RSS's safe distance with UN R157's numbers (braking up to ego.max_braking_mps2 between
# decisions when a leader brakes or cuts in), refuses a lane change that would make the new follower
# brake harder than 3 m/s2 or break RSS's distance either way, and lets no lane change start within
# 10 s of the last. Trained with the layer in the loop (docs/results/driver/).
base: ddqn_best.yaml
name: ddqn_rss
env:
  overrides:
    ego:
      longitudinal_safety: rss
      lane_change_safety: mobil_and_rss
      lane_change_interval_s: 10.0
