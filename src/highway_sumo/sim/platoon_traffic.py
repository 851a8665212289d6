"""One slow platoon in the ego's lane (``traffic.source: platoon``): car following, and when to pull out.

``traffic.vehicles`` cars start in the ego's lane ahead of it, the first ``traffic.first_gap_m`` ahead of the
ego's front bumper and each next one ``traffic.gap_m`` ahead of the last (bumper gaps, drawn). The whole
platoon starts at one speed drawn from ``traffic.initial_speed_mps``, its IDM v0 as well: the leader holds
it, and the others follow by SUMO's IDM, easing off where a gap is shorter than IDM's own. No car of it
changes lanes and the other lanes are empty: to pass it the ego has to leave its lane, a test of the
decision to overtake with nobody else to read.
"""

from __future__ import annotations

import numpy as np

from highway_sumo.config import EnvConfig
from highway_sumo.sim.ego import LANE_CHANGE_MODE_NO_CHECKS
from highway_sumo.sim.mobil import Mobil
from highway_sumo.sim.scene import place_cars
from highway_sumo.sim.snapshot import TrafficSnapshot
from highway_sumo.sim.traffic_plan import EgoStart, SpawnedVehicle
from highway_sumo.sim.view import SimulationView


class PlatoonTraffic:
    source = "platoon"

    def __init__(self, config: EnvConfig, mobil: Mobil):
        self.traffic = config.traffic
        self.car_length = config.vehicle.length_m

    def enter(self, sim: SimulationView, rng: np.random.Generator, ego: EgoStart) -> EgoStart:
        t = self.traffic
        speed = float(rng.uniform(*t.initial_speed_mps))
        cars, front = [], ego.position
        for k in range(t.vehicles):
            front += float(rng.uniform(*(t.first_gap_m if k == 0 else t.gap_m))) + self.car_length
            cars.append(SpawnedVehicle(f"car{k}", ego.lane, front, speed, speed, 0))
        place_cars(sim, cars, lambda vehicle, car: vehicle.setLaneChangeMode(car.id, LANE_CHANGE_MODE_NO_CHECKS))
        return ego

    def entered(self, sim: SimulationView, ego: EgoStart) -> EgoStart:
        for car in sim.traffic_plan:  # IDM's v0, after insertion as for every placed source
            sim.traci.vehicle.setMaxSpeed(car.id, car.desired_speed)
        return ego

    def steer(self, sim: SimulationView, snap: TrafficSnapshot | None) -> TrafficSnapshot | None:
        return snap  # SUMO's IDM drives the platoon; none of it changes lanes
