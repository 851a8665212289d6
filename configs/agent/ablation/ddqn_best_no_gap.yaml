# Ablation: ddqn_best without the gap feature (the first candidate; its test collisions were all
# lane changes into a car alongside, which x at 100 m scale barely shows).
base: ../ddqn_best.yaml
name: ddqn_best_no_gap
env:
  overrides:
    observation:
      layout: lanes
      features: [presence, x, y, vx, vy]
