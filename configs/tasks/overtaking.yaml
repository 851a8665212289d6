# Sparser traffic whose drivers want different speeds (IDM v0 drawn from 20-35 m/s per car, each starting at
# its own), so that slow cars block lanes and overtaking pays. Keys: src/highway_sumo/config/task.py.
description: 15 cars wanting 20-35 m/s each on three lanes, sparser than the paper's
env: paper
env_overrides:
  traffic.vehicles: 15
  traffic.density: 0.6
  traffic.desired_speed_mps: [20.0, 35.0]
  traffic.start_at_desired_speed: true
episode_s: 100.0
progress: distance
seeds:
  confirmatory_first: 1250010000
# tuned_reference: candidate 0 of 40 (search seed 0) on the 50 development seeds, by python scripts/results/tune_reference.py --task overtaking --candidates 40 --seed 0 --quick-episodes 20 --finalists 8 --episodes 50 --out docs/results/benchmark/tuning/overtaking
tuned_reference: {}
