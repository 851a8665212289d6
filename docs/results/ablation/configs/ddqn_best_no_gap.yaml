# Ablation: ddqn_best v1 without the gap feature (the first candidate; its test collisions were all
# lane changes into a car alongside, which x at 100 m scale barely shows). Run for 2000 episodes and
# stopped at 1200.
base: ddqn_best_v1.yaml
name: ddqn_best_no_gap
env:
  overrides:
    observation:
      layout: lanes
      features: [presence, x, y, vx, vy]
training:
  episodes: 2000
