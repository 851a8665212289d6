# Dueling DQN on a lower level with safety checks (beyond the paper; a shield: a labelled row, never
# the headline). The agent keeps choosing lanes and target speeds by meta-actions, and the
# hierarchical controller refuses a lane change that is unsafe for the new follower (MOBIL's
# criterion 3) or for the ego behind its new leader, and accelerates no harder than IDM would behind
# the ego's leaders (an ACC). With the checks doing its job there is no lane-change cost. Its agent
# is ddqn_best's before the closing-rate feature and the model selection (1000 episodes, the last
# network); docs/environment.md says what each check does.
base: ddqn.yaml
name: ddqn_safe
env:
  overrides:
    observation:
      layout: lanes            # leader and follower in the left, own and right lanes
      features: [presence, x, y, vx, vy, gap]  # gap: bumper distance, negative alongside (20 m scale)
    reward:
      headway_weight: 0.5      # training only: a time gap under 1.5 s costs up to 0.5 a step
      lane_change_cost: 0.0    # none: the checks do that job
    ego:
      lane_change_safety: mobil_and_ego
      longitudinal_safety: idm
dqn:
  gamma: 0.95                  # the paper's 0.8 sees ~5 s ahead: too short to value not crashing
  double_dqn: true
  mask_actions: true
  batch_size: 128
  buffer_size: 50000
  updates_per_frame: 0.25      # one gradient step every 4 frames (Stable-Baselines3's default train_freq)
  hard_update_period: 100
training:
  episodes: 1000
