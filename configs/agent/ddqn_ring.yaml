# Dueling DQN driving one car of the ring road (configs/env/ring.yaml), mixed autonomy's first test: 21
# human-model cars (IDM with noise) and one learned car, whose meta-actions step its target speed along
# 0..8 m/s over an ACC (ego.longitudinal_safety idm). Its reward is the paper's (its own speed) plus the
# whole ring's mean speed (reward.traffic_speed_weight: Flow's objective), with gamma 0.99: a damped wave
# pays only tens of seconds later (at gamma 0.95 the car drives as the humans do). Results against the
# all-human ring and FollowerStopper, and the levers: docs/results/ring/.
base: ddqn.yaml
name: ddqn_ring
env:
  config: ../env/ring.yaml
  overrides:
    reward:
      traffic_speed_weight: 1.0
dqn:
  gamma: 0.99
training:
  episodes: 150
  checkpoint_every_episodes: 25
evaluation:
  episodes: 10
