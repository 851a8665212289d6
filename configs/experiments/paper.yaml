# The study of the paper on the faithful scenario: both agents with the paper protocol for several
# seeds, evaluated with the reference model on the same held-out test seeds (keys in
# src/highway_sumo/config/). The best configuration has its own study: best.yaml.
name: paper
methods:
  dqn: ../agent/dqn.yaml
  ddqn: ../agent/ddqn.yaml
seeds: [0, 1, 2]
test_episodes: 50
adaptability:               # beyond the paper: denser, slower traffic than any training episode
  traffic:
    vehicles: 40
    density: 1.5
    initial_speed_mps: [17.0, 21.0]
parallel_jobs: 2
reference_curve_episodes: 200  # the reference does not learn: its level in Fig. 5-7
quick:                      # --quick: the same pipeline in minutes
  episodes: 20
  seeds: [0]
  test_episodes: 3
  episode_s: 15.0
