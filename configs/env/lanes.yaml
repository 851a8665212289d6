# The paper scenario observed per lane (registered as HighwaySumo-lanes-v0): the leader and follower
# in the left, own and right lanes, with the bumper gap, as configs/agent/ddqn_best.yaml sees it.
observation:
  layout: lanes
  features: [presence, x, y, vx, vy, gap]
