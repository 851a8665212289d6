# ddqn_best trained on the on-ramp merge (configs/env/merge.yaml) instead of the straight road: the
# same agent, reward shaping, budget and model selection; only the scenario differs (its validation
# seeds drive the merge too).
base: ddqn_best
name: ddqn_best_merge
env:
  config: merge
