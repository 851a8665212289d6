# A policy for the merge's controlled share (scripts/results/merge_share.py --learned): dueling DQN driving
# the ego on the merge (configs/env/merge.yaml) under an ACC (ego.longitudinal_safety idm: it never closes
# in harder than IDM, as SUMO's checks hold the controlled cars), rewarded by its own speed plus the mean
# speed of every car on the road (reward.traffic_speed_weight: Flow's objective), gamma 0.99 (the ring's
# lever). Deployed on the share, longitudinal only: its lane meta-actions are masked there.
base: ddqn
name: ddqn_merge_traffic
env:
  config: merge
  overrides:
    ego:
      longitudinal_safety: idm
    reward:
      traffic_speed_weight: 1.0
dqn:
  gamma: 0.99
  mask_actions: true
training:
  episodes: 800
  checkpoint_every_episodes: 100
evaluation:
  episodes: 10
