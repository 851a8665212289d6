"""Surrounding traffic: where the cars start, and when each of them decides a lane change.

Longitudinal control is SUMO's own IDM. Lane changes are ours: SUMO's autonomous lane changing is
switched off for these cars (lane-change mode 256: no own changes, TraCI requests executed while
avoiding immediate collisions) and MOBIL decides for each car once per decision period. Cars are
spread over ``decision_slots`` staggered groups, so decisions do not all fall on the same step.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from highway_sumo.config import EnvConfig
from highway_sumo.sim.idm import Idm

LANE_CHANGE_MODE_MOBIL = 256  # no autonomous changes; TraCI changes avoid immediate collisions
LANE_CHANGE_MODE_LC2013 = 1621  # SUMO's default: LC2013 decides


@dataclass(frozen=True)
class SpawnedVehicle:
    id: str
    lane: int
    position: float  # front bumper along the road
    speed: float
    desired_speed: float
    decision_slot: int


@dataclass(frozen=True)
class EgoStart:
    lane: int
    position: float  # front bumper along the road
    speed: float


def plan_traffic(config: EnvConfig, rng: np.random.Generator, ego: EgoStart) -> list[SpawnedVehicle]:
    """The surrounding cars of one episode, all ahead of the ego (``traffic.placement``).

    The draws happen in a fixed order, so one seed gives one scenario.
    """
    if config.traffic.placement == "highway_env":
        return _place_like_highway_env(config, rng, ego)
    return _place_per_lane(config, rng, ego.position)


def _place_like_highway_env(config: EnvConfig, rng: np.random.Generator, ego: EgoStart) -> list[SpawnedVehicle]:
    """highway-env's placement (1.12: ``Vehicle.create_random`` called by ``HighwayEnv._create_vehicles``
    with ``spacing = 1 / vehicles_density``): each car goes into a random lane, ahead of the last vehicle
    placed (the ego first) by (12 + v) * exp(-5/40 * lanes) / density * U(0.9, 1.1), v its own speed.

    highway-env measures positions at vehicle centres and we at front bumpers; for vehicles of one
    length the offsets between consecutive cars are the same. About one car in three lands in the
    lane of the car placed just before it, about 18 m bumper to bumper, where IDM brakes
    at its limit; with ``safe_start`` such a car moves forward to the gap at which its follower's IDM
    deceleration is exactly b, or b more than the follower's free-road braking where it drives faster
    than it wants (ours, not highway-env's: its starts brake at ACC_MAX).
    """
    traffic, lanes, length = config.traffic, config.road.lanes, config.vehicle.length_m
    idm = Idm(config)
    # per lane, the last vehicle placed there: (front position, speed, desired speed)
    last_in_lane: dict[int, tuple[float, float, float]] = {ego.lane: (ego.position, ego.speed, config.ego.max_speed_mps)}
    front, vehicles = ego.position, []
    for k in range(traffic.vehicles):
        lane = int(rng.integers(lanes))
        speed = rng.uniform(*traffic.initial_speed_mps)
        offset = traffic.placement_offset_m(speed, lanes)
        front = front + offset * rng.uniform(*traffic.spacing_jitter)
        desired = speed if traffic.desired_speed_mps is None else rng.uniform(*traffic.desired_speed_mps)
        slot = int(rng.integers(config.mobil.decision_slots))
        if traffic.start_at_desired_speed:
            speed = desired
        follower = last_in_lane.get(lane)
        if traffic.safe_start and follower is not None:
            f_front, f_speed, f_desired = follower
            # A follower faster than its own desired speed brakes on a free road already (IDM's free
            # term); the leader may then add b to that braking, where asking for b in all would need an
            # endless gap (traffic.desired_speed_mps below the initial speeds).
            target = min(-config.idm.b, idm.acceleration(f_speed, f_desired) - config.idm.b)
            gap = idm.gap_for_acceleration(f_speed, f_desired, speed, target)
            front = max(front, f_front + length + gap)
        vehicles.append(SpawnedVehicle(f"car{k}", lane, front, speed, desired, slot))
        last_in_lane[lane] = (front, speed, desired)
    return vehicles


def _place_per_lane(config: EnvConfig, rng: np.random.Generator, ego_position: float) -> list[SpawnedVehicle]:
    """M cars per lane, lane by lane, front to back, with random bumper gaps from the ego's front."""
    traffic, length = config.traffic, config.vehicle.length_m
    vehicles = []
    for lane in range(config.road.lanes):
        front = ego_position  # the ego's front bumper; each car's back must clear the previous front
        for k in range(traffic.vehicles_per_lane):
            gap = rng.uniform(*(traffic.first_gap_m if k == 0 else traffic.gap_m))
            front = front + gap + length
            speed = rng.uniform(*traffic.initial_speed_mps)
            desired = speed if traffic.desired_speed_mps is None else rng.uniform(*traffic.desired_speed_mps)
            slot = int(rng.integers(config.mobil.decision_slots))
            speed = desired if traffic.start_at_desired_speed else speed
            vehicles.append(SpawnedVehicle(f"car{lane}_{k}", lane, front, speed, desired, slot))
    return vehicles


def decision_period_steps(config: EnvConfig) -> int:
    """MOBIL's decision period (LANE_CHANGE_DELAY) in simulation steps."""
    return max(1, round(config.mobil.decision_period_s / config.simulation.step_s))


class DecisionSchedule:
    """Which cars take a MOBIL decision at a given simulation step."""

    def __init__(self, config: EnvConfig, vehicles: list[SpawnedVehicle]):
        period = decision_period_steps(config)
        slots = config.mobil.decision_slots
        self.period = period
        offsets = [round(k * period / slots) % period for k in range(slots)]
        self._by_phase: dict[int, list[str]] = {}
        for v in vehicles:
            self._by_phase.setdefault(offsets[v.decision_slot], []).append(v.id)

    def deciders(self, step: int) -> list[str]:
        return self._by_phase.get(step % self.period, [])
