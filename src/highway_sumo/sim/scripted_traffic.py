"""Scripted traffic: the few vehicles of a critical scenario, each driven by its script.

``traffic.source: scripted`` places ``traffic.actors`` relative to the ego's start. A scripted actor
is a test target: SUMO's safety is off for it (speed mode 0), it drives the speeds of its
``speed_changes`` and reacts to nobody, as a target vehicle on a test track does. An ``idm`` actor is
SUMO's IDM, which brakes for whatever is ahead of it. Both change lanes only when their script says
(lane-change mode 0: no own changes, the scripted ones regardless of others), over each change's own
``duration_s`` (SUMO's lateral speed limit, lane width / duration).
"""

from __future__ import annotations

import numpy as np

from highway_sumo.config import ActorConfig, EnvConfig
from highway_sumo.sim.mobil import Mobil
from highway_sumo.sim.ego import LANE_CHANGE_MODE_NO_CHECKS, SPEED_MODE_NO_CHECKS
from highway_sumo.sim.scene import place_cars
from highway_sumo.sim.snapshot import TrafficSnapshot
from highway_sumo.sim.traffic_plan import EgoStart, SpawnedVehicle
from highway_sumo.sim.view import SimulationView


class _ActorState:
    """Where an actor is in its script: the speed it was told, and the next events to fire."""

    def __init__(self, actor: ActorConfig):
        self.actor = actor
        self.speed = actor.speed_mps
        self.next_speed_change = 0
        self.next_lane_change = 0
        self.target_speed = actor.speed_mps
        self.rate = 0.0


class ScriptedTraffic:
    source = "scripted"

    def __init__(self, config: EnvConfig, mobil: Mobil):
        self.config = config
        self.dt = config.simulation.step_s
        self.states: dict[str, _ActorState] = {}

    def enter(self, sim: SimulationView, rng: np.random.Generator, ego: EgoStart) -> EgoStart:
        actors = self.config.traffic.actors
        self.states = {a.id: _ActorState(a) for a in actors}
        place_cars(sim, [SpawnedVehicle(a.id, a.lane, ego.position + a.position_m, a.speed_mps,
                                        a.desired_speed_mps or a.speed_mps, 0) for a in actors], self._added)
        return ego

    def _added(self, vehicle, car: SpawnedVehicle) -> None:
        vehicle.setLaneChangeMode(car.id, LANE_CHANGE_MODE_NO_CHECKS)
        if self.states[car.id].actor.driver == "scripted":
            vehicle.setSpeedMode(car.id, SPEED_MODE_NO_CHECKS)

    def entered(self, sim: SimulationView, ego: EgoStart) -> EgoStart:
        vehicle = sim.traci.vehicle
        for car in sim.traffic_plan:
            if self.states[car.id].actor.driver == "scripted":
                vehicle.setSpeed(car.id, car.speed)
            else:  # IDM's v0, set after insertion (SUMO refuses to insert a car faster than its maximum)
                vehicle.setMaxSpeed(car.id, car.desired_speed)
        return ego

    def steer(self, sim: SimulationView, snap: TrafficSnapshot | None) -> TrafficSnapshot | None:
        """Fire the events that are due at this step and move each scripted speed one step on."""
        v, now = sim.traci.vehicle, sim.time + 1e-9
        present = set(v.getIDList())
        for vid, state in self.states.items():
            if vid not in present:
                continue  # left the road
            actor = state.actor
            while state.next_speed_change < len(actor.speed_changes) and \
                    actor.speed_changes[state.next_speed_change].at_s <= now:
                change = actor.speed_changes[state.next_speed_change]
                state.target_speed, state.rate = change.speed_mps, change.rate_mps2
                state.next_speed_change += 1
            if state.next_lane_change < len(actor.lane_changes) and \
                    actor.lane_changes[state.next_lane_change].at_s <= now and vid not in sim.maneuvers:
                change = actor.lane_changes[state.next_lane_change]
                v.setMaxSpeedLat(vid, self.config.road.lane_width_m / change.duration_s)
                sim.start_lane_change(vid, v.getLaneIndex(vid), change.lane, change.duration_s)
                state.next_lane_change += 1
            if actor.driver == "scripted" and state.speed != state.target_speed:
                step = state.rate * self.dt
                state.speed = min(state.target_speed, state.speed + step) if state.target_speed > state.speed \
                    else max(state.target_speed, state.speed - step)
                v.setSpeed(vid, state.speed)
        return snap
