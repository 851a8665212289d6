# Try 2 on the flat overtaking task: more cars in the way. 30 cars wanting 20-35 m/s each, at the paper's density.
# Keys: src/highway_sumo/config/task.py.
description: overtaking in the paper's density, 30 cars wanting 20-35 m/s each
env: paper
env_overrides:
  traffic.desired_speed_mps: [20.0, 35.0]
  traffic.start_at_desired_speed: true
tuned_reference: {}
