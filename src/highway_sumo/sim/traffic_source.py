"""Where the surrounding cars come from and who steers them: chosen once, when the simulation is built.

The sources behind one interface (:class:`TrafficSource`):
- :class:`PlannedTraffic`: cars drawn from the episode's random stream (sim/traffic.py), driven by
  SUMO's IDM, changing lanes by our MOBIL on its decision schedule (or by SUMO's LC2013);
- ``RecordedTraffic`` (sim/recorded_traffic.py): the cars of a recorded FCD episode, told every
  recorded speed and lane change;
- ``ScriptedTraffic`` (sim/scripted_traffic.py): the few actors of a critical scenario, each on its script;
- ``FlowTraffic`` (sim/flow_traffic.py): a network's flows, inserted and driven by SUMO;
- ``RingTraffic`` (sim/ring_traffic.py): the ring road's cars, IDM with noise, driven by our code.
"""

from __future__ import annotations

from typing import Protocol

import numpy as np

from highway_sumo.config import EnvConfig
from highway_sumo.sim.flow_traffic import FlowTraffic
from highway_sumo.sim.mobil import Mobil
from highway_sumo.sim.recorded_traffic import RecordedTraffic
from highway_sumo.sim.ring_traffic import RingTraffic
from highway_sumo.sim.scripted_traffic import ScriptedTraffic
from highway_sumo.sim.snapshot import TrafficSnapshot
from highway_sumo.sim.view import SimulationView
from highway_sumo.sim.traffic import (
    LANE_CHANGE_MODE_LC2013, LANE_CHANGE_MODE_MOBIL, DecisionSchedule, EgoStart, SpawnedVehicle, plan_traffic,
)



class TrafficSource(Protocol):
    def start(self, rng: np.random.Generator, ego: EgoStart) -> tuple[list[SpawnedVehicle], EgoStart]:
        """The cars of a new episode, and where the ego starts (``ego`` unless the source says otherwise)."""

    def added(self, vehicle, car: SpawnedVehicle) -> None:
        """Right after ``car`` was added (``vehicle``: libsumo's or TraCI's vehicle domain)."""

    def inserted(self, vehicle, traffic: list[SpawnedVehicle]) -> None:
        """After the step that put every car on the road at t = 0."""

    def steer(self, sim: SimulationView, snap: TrafficSnapshot | None) -> TrafficSnapshot | None:
        """Commands for the cars before each simulation step; returns the snapshot, taken if it needed one."""


class PlannedTraffic:
    def __init__(self, config: EnvConfig, mobil: Mobil):
        self.config = config
        self.mobil = mobil
        self.reactive_mobil = config.mobil.model == "mobil"  # else SUMO's LC2013 decides
        self.lane_change_mode = LANE_CHANGE_MODE_MOBIL if self.reactive_mobil else LANE_CHANGE_MODE_LC2013
        self.schedule: DecisionSchedule | None = None

    def start(self, rng: np.random.Generator, ego: EgoStart) -> tuple[list[SpawnedVehicle], EgoStart]:
        return plan_traffic(self.config, rng, ego), ego

    def added(self, vehicle, car: SpawnedVehicle) -> None:
        vehicle.setLaneChangeMode(car.id, self.lane_change_mode)

    def inserted(self, vehicle, traffic: list[SpawnedVehicle]) -> None:
        # IDM's v0. Set after insertion: SUMO refuses to insert a car faster than its maximum speed.
        for car in traffic:
            vehicle.setMaxSpeed(car.id, car.desired_speed)
        self.schedule = DecisionSchedule(self.config, traffic) if self.reactive_mobil else None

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


def make_traffic_source(config: EnvConfig, mobil: Mobil) -> TrafficSource:
    if config.traffic.source == "flows":
        return FlowTraffic(config)
    if config.traffic.source == "ring":
        return RingTraffic(config)
    if config.traffic.source == "scripted":
        return ScriptedTraffic(config)
    if config.traffic.source == "fcd":
        return RecordedTraffic(config.traffic.replay_fcd, config.simulation.step_s,
                               config.simulation.lane_change_duration_s)
    return PlannedTraffic(config, mobil)
