# The paper scenario observed as highway-env's TimeToCollision (registered as HighwaySumo-ttc-v0):
# predicted collisions for three target speeds x three lanes x 10 s, shape (3, 3, 10).
observation:
  type: time_to_collision
