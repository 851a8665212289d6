# Ring round 1, lever: the whole ring's speed in the reward. This row has the paper's reward alone (the
# ego's own speed; reward.traffic_speed_weight 0), at ddqn_ring's gamma 0.99 (docs/results/ring/README.md).
base: ../../../../configs/agent/ddqn_ring.yaml
name: ddqn_ring_own_speed
env:
  overrides:
    reward:
      traffic_speed_weight: 0.0
