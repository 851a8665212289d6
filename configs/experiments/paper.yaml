# The study of the paper, done properly: both agents with the paper protocol for several seeds,
# evaluated with the reference model on the same held-out test seeds (keys in src/highway_sumo/config.py).
name: paper
methods:
  dqn: ../agent/dqn.yaml
  ddqn: ../agent/ddqn.yaml
seeds: [0, 1, 2]
test_episodes: 50
adaptability:               # section IV.C: a similar, unseen scenario
  traffic:
    vehicles_per_lane: 14   # denser traffic
    initial_speed_mps: [17.0, 21.0]
parallel_jobs: 2
quick:                      # --quick: the same pipeline in minutes
  episodes: 20
  seeds: [0]
  test_episodes: 3
  episode_s: 15.0
