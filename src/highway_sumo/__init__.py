"""highway-sumo: highway decision-making with deep RL on Eclipse SUMO.

``import highway_sumo`` registers ``HighwaySumo-v0`` with Gymnasium.
"""

import gymnasium as gym

__version__ = "0.1.0"

ENV_ID = "HighwaySumo-v0"

if ENV_ID not in gym.registry:
    gym.register(id=ENV_ID, entry_point="highway_sumo.env.highway_env:HighwaySumoEnv")

