# Ablation: ddqn_best with 1000 training episodes and a lighter model selection: 30 validation seeds
# per candidate, collision-free candidates first (collision_rate_limit 0). Its networks are the first
# 1000 episodes of ddqn_best's; model_last.pt is the cost 0.2 + closing_rate row's last network.
base: ddqn_best
name: ddqn_best_1000_episodes_validation_30
training:
  episodes: 1000
  validation:
    episodes: 30
    every_episodes: 100
    collision_rate_limit: 0.0
    ensemble: 1              # the single best candidate (as in that round), no further check
    check_episodes: 0
