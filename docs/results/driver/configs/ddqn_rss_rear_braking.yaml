# Development round 5: ddqn_rss_advantage_3 (the frozen ddqn_rss, cut-in caution with a 3 m/s speed
# advantage) with a training cost on the braking the ego asks of the car behind it, the judge's cut_in
# failures (training seed 0; docs/results/driver/README.md).
base: ddqn_rss_advantage_3.yaml
name: ddqn_rss_rear_braking
env:
  overrides:
    reward:
      rear_braking_weight: 5.0  # 0.6 m/s2 over the bar costs 3, about four steps of reward
