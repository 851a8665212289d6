"""Where the surrounding cars come from and who steers them: chosen once, when the simulation is built.

A traffic source is a class with a ``source`` name (the value of ``traffic.source`` that picks it) in a
module ``sim/NAME_traffic.py``, built from the env config and our MOBIL, and offering :class:`TrafficSource`.
:func:`make_traffic_source` finds every such class, so that a new source is one new file (and its name and
keys in config/env.py's ``TrafficConfig``). The sources:
- ``PlannedTraffic`` (sim/planned_traffic.py, ``idm_mobil``): cars drawn from the episode's random stream,
  driven by SUMO's IDM, changing lanes by our MOBIL on its decision schedule (or by SUMO's LC2013);
- ``RecordedTraffic`` (sim/recorded_traffic.py, ``fcd``): the cars of a recorded FCD episode, told every
  recorded speed and lane change;
- ``ScriptedTraffic`` (sim/scripted_traffic.py, ``scripted``): the few actors of a critical scenario, each on
  its script;
- ``FlowTraffic`` (sim/flow_traffic.py, ``flows``): a network's flows, inserted and driven by SUMO;
- ``RingTraffic`` (sim/ring_traffic.py, ``ring``): the ring road's cars, IDM with noise, driven by our code;
- ``PlatoonTraffic`` (sim/platoon_traffic.py, ``platoon``): one slow platoon in the ego's lane.
"""

from __future__ import annotations

from functools import cache
from pathlib import Path
from typing import Protocol

import numpy as np

from highway_sumo.config import EnvConfig
from highway_sumo.sim.by_name import classes_by_name
from highway_sumo.sim.mobil import Mobil
from highway_sumo.sim.snapshot import TrafficSnapshot
from highway_sumo.sim.traffic_plan import EgoStart
from highway_sumo.sim.view import SimulationView


class TrafficSource(Protocol):
    """A traffic kind: its part of an episode's start (sim/scene.py) and its commands at every step."""

    source: str  # the traffic.source that picks it

    def __init__(self, config: EnvConfig, mobil: Mobil): ...

    def enter(self, sim: SimulationView, rng: np.random.Generator, ego: EgoStart) -> EgoStart:
        """Before the ego is on the road: the cars of a new episode (sim/scene.py's place_cars) or the traffic's
        warm-up; returns where the ego starts (``ego`` unless the source says otherwise)."""

    def entered(self, sim: SimulationView, ego: EgoStart) -> EgoStart:
        """Once the ego is on the road; returns where its episode starts (``ego`` unless the source drove on)."""

    def steer(self, sim: SimulationView, snap: TrafficSnapshot | None) -> TrafficSnapshot | None:
        """Commands for the cars before each simulation step; returns the snapshot, taken if it needed one."""


@cache
def traffic_sources() -> dict[str, type]:
    """``traffic.source`` -> its class: each class with a ``source`` name in a module sim/*_traffic.py."""
    return classes_by_name(__package__, Path(__file__).parent, "*_traffic.py", "source")


def make_traffic_source(config: EnvConfig, mobil: Mobil) -> TrafficSource:
    return traffic_sources()[config.traffic.source](config, mobil)
