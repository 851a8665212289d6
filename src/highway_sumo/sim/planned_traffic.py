"""The paper's traffic (``traffic.source: idm_mobil``): cars drawn from the episode's random stream
(sim/traffic_plan.py), driven by SUMO's IDM, changing lanes by our MOBIL on its decision schedule (or by SUMO's
LC2013, ``mobil.model: lc2013``)."""

from __future__ import annotations

import numpy as np

from highway_sumo.config import EnvConfig
from highway_sumo.sim.mobil import Mobil
from highway_sumo.sim.scene import place_cars
from highway_sumo.sim.snapshot import TrafficSnapshot
from highway_sumo.sim.traffic_plan import (
    LANE_CHANGE_MODE_LC2013, LANE_CHANGE_MODE_MOBIL, DecisionSchedule, EgoStart, SpawnedVehicle, plan_traffic,
)
from highway_sumo.sim.view import SimulationView


class PlannedTraffic:
    source = "idm_mobil"

    def __init__(self, config: EnvConfig, mobil: Mobil):
        self.config = config
        self.mobil = mobil
        self.reactive_mobil = config.mobil.model == "mobil"  # else SUMO's LC2013 decides
        self.lane_change_mode = LANE_CHANGE_MODE_MOBIL if self.reactive_mobil else LANE_CHANGE_MODE_LC2013
        self.schedule: DecisionSchedule | None = None

    def enter(self, sim: SimulationView, rng: np.random.Generator, ego: EgoStart) -> EgoStart:
        place_cars(sim, plan_traffic(self.config, rng, ego), self._added)
        return ego

    def _added(self, vehicle, car: SpawnedVehicle) -> None:
        vehicle.setLaneChangeMode(car.id, self.lane_change_mode)

    def entered(self, sim: SimulationView, ego: EgoStart) -> EgoStart:
        # IDM's v0. Set after insertion: SUMO refuses to insert a car faster than its maximum speed.
        for car in sim.traffic_plan:
            sim.traci.vehicle.setMaxSpeed(car.id, car.desired_speed)
        self.schedule = DecisionSchedule(self.config, sim.traffic_plan) if self.reactive_mobil else None
        return ego

    def steer(self, sim: SimulationView, snap: TrafficSnapshot | None) -> TrafficSnapshot | None:
        """MOBIL decisions of the cars whose turn it is (and that are not changing lane already)."""
        deciders = self.schedule.deciders(sim.step_index) if self.schedule else []
        deciders = [d for d in deciders if d not in sim.maneuvers]
        if not deciders:
            return snap
        snap = snap or sim.snapshot()
        for vid in deciders:
            if vid not in snap.by_id:
                continue  # left the road
            target = self.mobil.decide(snap, vid)
            if target is not None:
                sim.start_lane_change(vid, snap.by_id[vid].lane, target)
                snap.move(vid, target)  # later deciders of this step see it in its new lane
        return snap
