# The paper scenario observed as highway-env's OccupancyGrid (registered as HighwaySumo-grid-v0):
# presence, relative speeds and the road on 5 m cells around the ego, shape (4, 11, 11).
observation:
  type: occupancy_grid
