# Development round 1, row 2: ddqn_rss as it was on December 19 before the cut-in caution, without the
# headway cost (training seed 0; docs/results/driver/README.md).
base: ../../../../configs/agent/ddqn_best.yaml
name: ddqn_rss_no_headway
env:
  overrides:
    reward:
      headway_weight: 0.0
    ego:
      longitudinal_safety: rss
      lane_change_safety: mobil_and_rss
      lane_change_interval_s: 10.0
