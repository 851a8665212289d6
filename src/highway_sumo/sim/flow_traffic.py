"""A network's traffic (``traffic.source: flows``): SUMO's own streams of cars, not ours to steer.

The flows of ``traffic.flows`` (and a user's ``traffic.routes_file``) enter where SUMO finds room,
drive by SUMO's IDM with the ``idm`` parameters, draw their desired speeds from SUMO's seed and
change lanes by SUMO's LC2013, which plans the strategic changes a merge, a lane drop or an exit
needs (our MOBIL, which drives the straight road's traffic, has no strategic term: it would never
leave an ending lane). Before the ego enters, the traffic runs ``warmup_s`` alone, so that the ego meets a
road in its steady state, not an empty one.
"""

from __future__ import annotations

import numpy as np

from highway_sumo.config import EnvConfig
from highway_sumo.sim.mobil import Mobil
from highway_sumo.sim.snapshot import TrafficSnapshot
from highway_sumo.sim.traffic_plan import EgoStart
from highway_sumo.sim.view import SimulationView


class FlowTraffic:
    source = "flows"

    def __init__(self, config: EnvConfig, mobil: Mobil):
        self.warmup_steps = round(config.traffic.warmup_s / config.simulation.step_s)

    def enter(self, sim: SimulationView, rng: np.random.Generator, ego: EgoStart) -> EgoStart:
        """SUMO inserts the cars (none is planned); they run alone before the ego enters."""
        for _ in range(self.warmup_steps):
            sim.traci.simulationStep()
        return ego

    def entered(self, sim: SimulationView, ego: EgoStart) -> EgoStart:
        return ego

    def steer(self, sim: SimulationView, snap: TrafficSnapshot | None) -> TrafficSnapshot | None:
        # LC2013 and SUMO's IDM drive them; a controlled car (env/controlled_share.py) is told its new target speed
        set_speed = sim.traci.vehicle.setSpeed
        for vid in sim.controlled.take_changed():
            set_speed(vid, sim.controlled.targets[vid])
        return snap
