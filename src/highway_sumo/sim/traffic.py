"""Surrounding traffic: where the 3M cars start, and when each of them decides a lane change.

Longitudinal control is SUMO's own IDM. Lane changes are ours: SUMO's autonomous lane changing is
switched off for these cars (lane-change mode 256: no own changes, TraCI requests executed while
avoiding immediate collisions) and MOBIL decides for each car once per decision period. Cars are
spread over ``decision_slots`` staggered groups, so decisions do not all fall on the same step.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from highway_sumo.config import EnvConfig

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


def plan_traffic(config: EnvConfig, rng: np.random.Generator, ego_position: float) -> list[SpawnedVehicle]:
    """M cars per lane, all ahead of the ego, with random bumper gaps and speeds.

    The draws happen in a fixed order (lane by lane, front to back), so one seed gives one scenario.
    """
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
