# The headline of issue 8: the best configuration, 3 training seeds x 50 held-out test seeds, with the
# reference model on the same seeds (keys in src/highway_sumo/config/).
name: best
methods:
  ddqn_best: ../agent/ddqn_best.yaml
seeds: [0, 1, 2]
test_episodes: 50
adaptability:               # beyond the paper: denser, slower traffic than any training episode
  traffic:
    vehicles: 40
    density: 1.5
    initial_speed_mps: [17.0, 21.0]
parallel_jobs: 2
reference_curve_episodes: 200  # the reference does not learn: its level in Fig. 5-7
quick:
  episodes: 20
  seeds: [0]
  test_episodes: 3
  episode_s: 15.0
