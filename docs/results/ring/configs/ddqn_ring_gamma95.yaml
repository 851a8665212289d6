# Ring round 1, lever: gamma. This row has gamma 0.95 (a 20 s horizon) against ddqn_ring's 0.99
# (docs/results/ring/README.md).
base: ../../../../configs/agent/ddqn_ring.yaml
name: ddqn_ring_gamma95
dqn:
  gamma: 0.95
