"""The ring road's traffic (``traffic.source: ring``): human-model cars that make stop-and-go waves.

``traffic.vehicles`` cars and the ego start evenly spaced round the ring (``road.network: ring``) at
``traffic.initial_speed_mps`` (the classic ring starts from rest). Our code drives every car at every
simulation step, as Flow's human models are driven: IDM (sim/idm.py, the ``idm`` parameters, v0 its
desired speed) behind the car ahead on the ring, plus Gaussian noise of ``accel_noise_mps2 *
sqrt(step_s)``, no harder than ``idm.emergency_decel``, SUMO told the speed (its own checks off). A
uniform ring is string-unstable under IDM: the noise grows into waves in a few minutes.

Before the episode begins, every car, the ego too, drives so for ``traffic.warmup_s``, so that the
ego's driver meets the waves. The noise of every car, the ego's slot included whoever drives it, is
drawn at every step from the episode's stream, so that two drivers of the ego on one seed meet the
same noise.

Mixed autonomy (``traffic.controlled_vehicles``): after the warm-up, that many of the cars, spread
evenly round the ring (:func:`controlled_ids`), drive as an agent's ego does: toward the target speed
the simulation's controlled cars hold for each (sim/controlled_cars.py; the meta-actions', which
env/parallel_env.py sets) by the ego's lower level, and with ``ego.longitudinal_safety: idm`` no harder
than IDM toward ``ego.max_speed_mps`` behind their leader (the ego's ACC); their noise is drawn and left
unused. The simulation lists a controlled car that collides, with its partner and SUMO's collision type.
"""

from __future__ import annotations

import math

import numpy as np

from highway_sumo.config import EnvConfig
from highway_sumo.sim.controlled_cars import ControlledCars
from highway_sumo.sim.ego import LANE_CHANGE_MODE_NO_CHECKS, SPEED_MODE_NO_CHECKS, EgoLowLevel
from highway_sumo.sim.idm import Idm
from highway_sumo.sim.mobil import Mobil
from highway_sumo.sim.scene import place_cars
from highway_sumo.sim.snapshot import TrafficSnapshot
from highway_sumo.sim.sumo_files import EGO_ID
from highway_sumo.sim.traffic_plan import EgoStart, SpawnedVehicle
from highway_sumo.sim.view import SimulationView


def controlled_ids(config: EnvConfig) -> list[str]:
    """The ids of the cars ``traffic.controlled_vehicles`` drives: car k starts k + 1 spacings ahead of the
    ego, so the controlled ones are those nearest to an even split of the ring among them and the ego."""
    cars, controlled = config.traffic.vehicles, config.traffic.controlled_vehicles
    return [f"car{round((j + 1) * (cars + 1) / (controlled + 1)) - 1}" for j in range(controlled)]


class RingTraffic:
    source = "ring"

    def __init__(self, config: EnvConfig, mobil: Mobil):
        self.config = config
        self.idm = Idm(config)
        self.length = config.road.length_m
        self.car_length = config.vehicle.length_m
        self.dt = config.simulation.step_s
        self.noise_scale = config.traffic.accel_noise_mps2 * math.sqrt(self.dt)
        self.max_braking = config.idm.emergency_decel
        self.warmup_steps = round(config.traffic.warmup_s / self.dt)
        self.noise = np.random.default_rng(0)
        self.ids: list[str] = []  # the cars, then the ego: the order of the noise draws
        self.desired: dict[str, float] = {}
        self.ego_accel = 0.0  # what the ring's model would do in the ego's place this step
        self.controlled = controlled_ids(config)
        self.cars = ControlledCars()  # the simulation's (enter takes it): their targets, once the warm-up is over
        self.low = EgoLowLevel(config)
        self.acc = config.ego.longitudinal_safety == "idm"
        self.top_speed = config.ego.max_speed_mps

    def enter(self, sim: SimulationView, rng: np.random.Generator, ego: EgoStart) -> EgoStart:
        """The cars evenly spaced round the ring ahead of the ego, each with its drawn speed."""
        t = self.config.traffic
        count = t.vehicles
        spacing = self.length / (count + 1)  # that they fit, the config checked

        def desired_speed() -> float:  # IDM's v0: drawn, or the road's speed limit
            return float(rng.uniform(*t.desired_speed_mps)) if t.desired_speed_mps else self.config.road.speed_limit_mps

        cars = []
        for k in range(count):
            speed = float(rng.uniform(*t.initial_speed_mps))
            position = (ego.position + (k + 1) * spacing) % self.length
            cars.append(SpawnedVehicle(f"car{k}", 0, position, speed, desired_speed(), 0))
        self.desired = {c.id: c.desired_speed for c in cars}
        self.desired[EGO_ID] = desired_speed()  # while the ring's model drives the ego: a human's v0
        self.noise = np.random.default_rng(int(rng.integers(2**63 - 1)))
        self.ids = [c.id for c in cars] + [EGO_ID]
        self.cars = sim.controlled  # none until the warm-up is over: every car human
        place_cars(sim, cars, self._added)
        return ego

    @staticmethod
    def _added(vehicle, car: SpawnedVehicle) -> None:
        vehicle.setSpeedMode(car.id, SPEED_MODE_NO_CHECKS)
        vehicle.setLaneChangeMode(car.id, LANE_CHANGE_MODE_NO_CHECKS)

    def entered(self, sim: SimulationView, ego: EgoStart) -> EgoStart:
        """Every car drives as the ring's traffic does until its waves have formed; the ego's episode starts then."""
        self._warm_up(sim)
        v = sim.traci.vehicle
        return EgoStart(ego.lane, sim.road.position(v, EGO_ID), v.getSpeed(EGO_ID))

    def accelerations(self, snap: TrafficSnapshot) -> dict[str, float]:
        """Every car's next acceleration by the ring's model, the ego's included, behind the car ahead."""
        states = snap.by_id
        ring = sorted(states.values(), key=lambda s: s.position % self.length)
        noise = self.noise.normal(0.0, 1.0, len(self.ids)) * self.noise_scale if self.noise_scale else None
        accel, controlled = {}, {}
        for k, car in enumerate(ring):
            leader = ring[(k + 1) % len(ring)]
            gap = (leader.position - car.position) % self.length - self.car_length
            target = self.cars.targets.get(car.id)
            if target is None:
                accel[car.id] = self.idm.acceleration(car.speed, self.desired[car.id], gap, leader.speed)
            else:  # an agent's car: the ego's lower level toward its target, under the ego's ACC
                a = self.low.speed_accel(car.speed, target)
                if self.acc:
                    a = min(a, self.idm.acceleration(car.speed, self.top_speed, gap, leader.speed))
                controlled[car.id] = self.low.clip_emergency(a)
        if noise is not None:
            for vid, n in zip(self.ids, noise):
                if vid in accel:
                    accel[vid] += float(n)
        return {**{vid: max(a, -self.max_braking) for vid, a in accel.items()}, **controlled}

    def steer(self, sim: SimulationView, snap: TrafficSnapshot | None) -> TrafficSnapshot | None:
        """Tell every car but the ego its next speed; keep the ego's acceleration for ``ego.driver: human``."""
        snap = snap or sim.snapshot()
        accel = self.accelerations(snap)
        set_speed = sim.traci.vehicle.setSpeed
        for vid, a in accel.items():
            if vid == EGO_ID:
                continue
            speed = snap.by_id[vid].speed
            set_speed(vid, self.low.next_speed(speed, a) if vid in self.cars.targets else max(0.0, speed + a * self.dt))
        self.ego_accel = accel.get(EGO_ID, 0.0)
        return snap

    def _warm_up(self, sim: SimulationView) -> None:
        """Every car, the ego too, drives by the ring's model for ``traffic.warmup_s``."""
        vehicle = sim.traci.vehicle
        for _ in range(self.warmup_steps):
            snap = self.steer(sim, None)
            vehicle.setSpeed(EGO_ID, max(0.0, snap.by_id[EGO_ID].speed + self.ego_accel * self.dt))
            sim.traci.simulationStep()
        # From now on the controlled cars hold the grid speed nearest to theirs, until an agent says otherwise.
        grid = self.config.ego.target_speeds_mps
        for vid in self.controlled:
            self.cars.set_target(vid, min(grid, key=lambda g: abs(g - vehicle.getSpeed(vid))))
