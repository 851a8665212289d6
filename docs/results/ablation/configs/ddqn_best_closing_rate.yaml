# Ablation: ddqn_best plus the closing_rate feature alone (no unsafe-lane-change cost): does seeing
# 1 / time to collision with each observed car make its lane changes safer by itself?
base: ddqn_best_v2.yaml
name: ddqn_best_closing_rate
env:
  overrides:
    observation:
      features: [presence, x, y, vx, vy, gap, closing_rate]
