# Ablation: the cost 0.2 + closing_rate configuration with model selection on validation seeds
# (training.validation): every 100 episodes the greedy network is a candidate; after training each
# drives 30 validation episodes (seeds 1.5e9 + k, disjoint from training and test) and model.pt is
# the one with the fewest collisions, then the highest normalised return. Training is unchanged:
# model_last.pt is the closing-rate row's network.
base: ddqn_best_unsafe_lane_change_cost_0.2_closing_rate.yaml
name: ddqn_best_unsafe_lane_change_cost_0.2_closing_rate_validation
training:
  validation:
    episodes: 30
    every_episodes: 100
