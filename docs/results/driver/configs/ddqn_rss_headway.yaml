# Development round 1, row 1: ddqn_rss as it was on December 19 before the cut-in caution, with
# ddqn_best's headway cost (0.5 a step under 1.5 s; training seed 0; docs/results/driver/README.md).
base: ../../../../configs/agent/ddqn_best.yaml
name: ddqn_rss
env:
  overrides:
    ego:
      longitudinal_safety: rss
      lane_change_safety: mobil_and_rss
      lane_change_interval_s: 10.0
