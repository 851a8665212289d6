"""highway-sumo: highway decision-making with deep RL on Eclipse SUMO.

``import highway_sumo`` registers ``HighwaySumo-v0`` (the paper scenario) and its variants with
Gymnasium, each with the shipped env config of the same name (``configs/env/``).
"""

from highway_sumo.interrupts import end_with_parent as _end_with_parent

_end_with_parent()  # first: a worker that imports the package as it runs ends with its parent (interrupts.py)

import gymnasium as gym  # noqa: E402 - after the line above, which must come before any slow import

__version__ = "0.1.0"

ENV_ID = "HighwaySumo-v0"
# id -> shipped env config: denser, slower traffic; the per-lane observation; SUMO's LC2013 traffic;
# highway-env's OccupancyGrid and TimeToCollision observations and its ContinuousAction; the road
# networks: an on-ramp merge (the ego on the main road, or on the ramp), a lane drop, an exit; the ring road.
VARIANTS = {ENV_ID: "paper", "HighwaySumo-dense-v0": "dense", "HighwaySumo-lanes-v0": "lanes",
            "HighwaySumo-lc2013-v0": "lc2013", "HighwaySumo-grid-v0": "occupancy_grid",
            "HighwaySumo-ttc-v0": "time_to_collision", "HighwaySumo-continuous-v0": "continuous",
            "HighwaySumo-merge-v0": "merge", "HighwaySumo-merge-ramp-v0": "merge_from_ramp",
            "HighwaySumo-lane-drop-v0": "lane_drop", "HighwaySumo-exit-v0": "exit", "HighwaySumo-ring-v0": "ring"}

for _id, _config in VARIANTS.items():
    if _id not in gym.registry:
        # The entry point adds the TimeLimit of the configured episode (env.spec.max_episode_steps).
        gym.register(id=_id, entry_point="highway_sumo.env.highway_env:make_registered", kwargs={"config": _config})


def parallel_env(controlled_vehicles: int = 2, **config):
    """A PettingZoo ParallelEnv of ``controlled_vehicles`` learned cars on the ring road, the ego among them
    (env/parallel_env.py; ``config``: ``config=`` a shipped name or YAML, and overrides as ``gym.make`` takes
    them). Imported when called, as the registrations above are: ``import highway_sumo`` stays light."""
    from importlib import import_module

    return import_module("highway_sumo.env.parallel_env").RingParallelEnv(controlled_vehicles, **config)
