# ddqn_best trained on one road network (configs/env/exit.yaml) instead of the straight road, with
# the lane_end feature (how far each observed lane goes on along the ego's route), which the
# straight road's driver lacks. Half ddqn_best's budget (1000 episodes, 10 candidates), to fit a
# session; the same agent, reward shaping and model selection otherwise.
base: ddqn_best
name: ddqn_best_exit
env:
  config: exit
  overrides:
    observation:
      layout: lanes
      features: [presence, x, y, vx, vy, gap, closing_rate, lane_end]
training:
  episodes: 1000
