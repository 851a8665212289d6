# The ddqn_best of the previous round (docs/results/best_study_v3/): model.pt the single best candidate
# on the validation seeds, no further check. Its runs are ddqn_best's: the same training.
base: ddqn_best
name: ddqn_best_v3
training:
  validation:
    ensemble: 1
    check_episodes: 0
