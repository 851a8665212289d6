# The round "unsafe-lane-change cost and the closing-rate feature" of README.md (1000 training
# episodes, the same 50 test seeds), as one manifest: python scripts/results/ablation.py --manifest THIS
# trains every run that is missing (runs/ablation/NAME_seedS), then writes the table beside it
# (--out to put it elsewhere). The row resumed to 2000 episodes is not in it (train --resume
# --episodes 2000 on its seed-0 run, then --row).
runs: runs/ablation
test_episodes: 50
rows:
  - label: ddqn_best + unsafe-lane-change cost 0.1, 1000 ep
    config: configs/ddqn_best_unsafe_lane_change_cost_0.1.yaml
    seeds: [0]
  - label: ddqn_best + unsafe-lane-change cost 0.2, 1000 ep, 3 seeds
    config: configs/ddqn_best_unsafe_lane_change_cost_0.2.yaml
    seeds: [0, 1, 2]
  - label: ... epsilon to 0.01, 1000 ep
    config: configs/ddqn_best_unsafe_lane_change_cost_0.2_epsilon_0.01.yaml
    seeds: [0, 1, 2]
  - label: ddqn_best + unsafe-lane-change cost 0.2 + closing_rate feature, 1000 ep
    config: configs/ddqn_best_unsafe_lane_change_cost_0.2_closing_rate.yaml
    seeds: [0, 1, 2]
  - label: ddqn_best + closing_rate feature alone (no unsafe-lane-change cost), 1000 ep
    config: configs/ddqn_best_closing_rate.yaml
    seeds: [0, 1, 2]
