# The paper scenario driven by highway-env's ContinuousAction (registered as HighwaySumo-continuous-v0):
# an acceleration in [-1, 1] (-5 to 5 m/s2) and a lane-change intent (> 1/3 left, < -1/3 right).
action:
  type: continuous
  lateral: true
