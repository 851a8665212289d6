# Development round 4: ddqn_rss (the frozen recipe, cut-in caution on) with the caution's speed
# advantage of 3 m/s trained in the loop (training seed 0; docs/results/driver/README.md).
base: ../../../../configs/agent/ddqn_rss.yaml
name: ddqn_rss_advantage_3
env:
  overrides:
    safety_layer:
      cut_in_speed_advantage_mps: 3.0
