# Ablation: ddqn_best trained 2000 episodes (the paper's budget) with model selection on 100
# validation seeds per candidate, where a candidate colliding in at most 1 of 100 competes on return
# (ddqn_best: 30 seeds, collision-free only). Its first 1000 episodes are ddqn_best's.
base: ../ddqn_best.yaml
name: ddqn_best_2000_episodes_validation_100
training:
  episodes: 2000
  validation:
    episodes: 100
    every_episodes: 100
    collision_rate_limit: 0.01
