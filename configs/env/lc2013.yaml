# The paper scenario with SUMO's own LC2013 lane-change model for the traffic instead of our MOBIL
# (registered as HighwaySumo-lc2013-v0).
mobil:
  model: lc2013
