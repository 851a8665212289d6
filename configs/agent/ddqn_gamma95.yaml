# Dueling DQN with gamma 0.95, beyond the paper (which uses 0.8): far fewer collisions.
base: ddqn.yaml
name: ddqn_gamma95
dqn:
  gamma: 0.95
