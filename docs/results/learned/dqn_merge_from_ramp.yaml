# The paper's DQN (configs/agent/dqn.yaml: its network, gamma, reward, no model selection) on the merge_from_ramp
# task's road, with the lane_end feature that ddqn_best_merge_from_ramp has (without it no driver sees the
# acceleration lane end) and that run's budget: 1000 episodes, two workers.
#   highway-sumo train --config docs/results/learned/dqn_merge_from_ramp.yaml --task merge_from_ramp --seed 0 \
#       --out runs/learned/dqn_merge_from_ramp_seed0
base: dqn
name: dqn_merge_from_ramp
env:
  config: merge_from_ramp
  overrides:
    observation:
      layout: lanes
      features: [presence, x, y, vx, vy, gap, closing_rate, lane_end]
training:
  episodes: 1000
  workers: 2
