# Ring round 1, lever: gamma 0.99 (a 100 s horizon: a damped wave pays only after tens of seconds),
# against ddqn_ring's 0.95 (docs/results/ring/README.md).
base: ../../../../configs/agent/ddqn_ring.yaml
name: ddqn_ring_gamma99
dqn:
  gamma: 0.99
