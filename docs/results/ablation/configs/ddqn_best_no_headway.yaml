# Ablation: ddqn_best without the (leader) headway term: does the lane-change cost need it?
base: ddqn_best_v2.yaml
name: ddqn_best_no_headway
env:
  overrides:
    reward:
      headway_weight: 0.0
