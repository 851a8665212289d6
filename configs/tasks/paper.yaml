# The paper highway (Liao et al.): 30 cars at 20-23 m/s ahead of the ego on three lanes, 100 s. Kept as the
# study's task; its headroom was measured flat (docs/results/benchmark/). Keys: src/highway_sumo/config/task.py.
description: the paper's highway, 30 cars at 20-23 m/s on three lanes
env: paper
episode_s: 100.0
progress: distance
# tuned_reference: candidate 0 of 40 (search seed 0) on the 50 development seeds, by python scripts/results/tune_reference.py --task paper --candidates 40 --seed 0 --quick-episodes 20 --finalists 8 --episodes 50 --out docs/results/benchmark/tuning/paper
tuned_reference: {}
