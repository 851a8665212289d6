"""Who chooses the ego's target lane and acceleration at each simulation step, chosen once.

- :class:`AgentDriver`: the targets the meta-actions set (env/actions.py), tracked by the lower
  level's P control on speed (sim/ego.py), or an acceleration action's acceleration
  (env/action_types.py); with ``ego.longitudinal_safety: idm`` never harder than IDM would
  accelerate behind the ego's leaders (beyond the paper);
- :class:`ReferenceDriver`: the paper's reference model, IDM for speed and MOBIL for lanes with the
  traffic's parameters, at every step (IDM) and on MOBIL's decision period (lanes); on a network
  also the strategic changes its route needs (toward a lane that leads on, within
  ``mobil.strategic_lookahead_m`` of its lane's end, where MOBIL's safety criterion allows) and
  IDM braking for the end of its lane as for a stopped car;
- :class:`CompetentDriver`: UN R157's careful and competent human driver (``competent_driver``):
  its lane and start speed until a hazard ahead, then after a reaction time braking up to a limit.
"""

from __future__ import annotations

import math
from typing import Protocol

from highway_sumo.config import EnvConfig
from highway_sumo.sim.ego import EgoLowLevel
from highway_sumo.sim.mobil import Mobil
from highway_sumo.sim.network import EGO_ID
from highway_sumo.sim.snapshot import TrafficSnapshot, VehicleState
from highway_sumo.sim.view import SimulationView
from highway_sumo.sim.traffic import decision_period_steps



class EgoDriver(Protocol):
    needs_snapshot: bool  # whether control() reads the traffic snapshot

    def control(self, sim: SimulationView, snap: TrafficSnapshot | None, speed: float) -> tuple[int, float]:
        """The target lane and the acceleration for the next simulation step."""


def leaders_accel(mobil: Mobil, snap: TrafficSnapshot, sim: SimulationView) -> float:
    """IDM's acceleration for the ego behind the nearer leader of the lanes it occupies (both while
    it changes lane), with the ego's desired speed (its top speed) as v0."""
    ego = snap.by_id[EGO_ID]
    changing = sim.maneuvers.get(EGO_ID)
    lanes = {ego.lane} | ({changing.to_lane} if changing else set())
    return min(mobil.follow_accel(snap, ego, snap.leader(lane, ego.position, exclude=EGO_ID)) for lane in lanes)


class AgentDriver:
    def __init__(self, config: EnvConfig, mobil: Mobil, low: EgoLowLevel):
        self.mobil = mobil
        self.low = low
        self.keeps_distance = config.ego.longitudinal_safety == "idm"
        self.needs_snapshot = self.keeps_distance

    def control(self, sim: SimulationView, snap: TrafficSnapshot | None, speed: float) -> tuple[int, float]:
        if sim.target_accel is not None:  # an acceleration action (env/action_types.py)
            accel = self.low.clip_accel(sim.target_accel)
        else:
            accel = self.low.speed_accel(speed, sim.target_speed)
        if self.keeps_distance:
            accel = self.low.clip_accel(min(accel, leaders_accel(self.mobil, snap, sim)))
        return sim.target_lane, accel


class ReferenceDriver:
    needs_snapshot = True

    def __init__(self, config: EnvConfig, mobil: Mobil, low: EgoLowLevel):
        self.mobil = mobil
        self.low = low
        self.decision_period = decision_period_steps(config)
        self.lookahead = config.mobil.strategic_lookahead_m
        self.b_safe_mandatory = config.mobil.b_safe_mandatory
        self.gap_seeking_decel = config.mobil.gap_seeking_decel_mps2
        self.seeking_gap = False  # a strategic change it needs is not safe yet: it drops back to find a gap

    def control(self, sim: SimulationView, snap: TrafficSnapshot | None, speed: float) -> tuple[int, float]:
        ego = snap.by_id[EGO_ID]
        accel = leaders_accel(self.mobil, snap, sim)
        if sim.step_index == 0:
            self.seeking_gap = False
        ends = sim.road.lane_ends(sim.traci.vehicle, EGO_ID) if sim.road.is_network else {}
        lane_end, _ = ends.get(ego.lane, (math.inf, 0))
        if lane_end < math.inf:  # the end of its lane is a stopped car to IDM
            wall = VehicleState("lane end", ego.lane, ego.position + lane_end + snap.vehicle_length, 0.0, 0.0)
            accel = min(accel, self.mobil.follow_accel(snap, ego, wall))
        target_lane = ego.lane
        if sim.step_index % self.decision_period == 0 and EGO_ID not in sim.maneuvers:
            decided = self._network_lane(snap, ends) if sim.road.is_network else self.mobil.decide(snap, EGO_ID)
            target_lane = ego.lane if decided is None else decided
        if self.seeking_gap:
            accel = min(accel, -self.gap_seeking_decel)
        return target_lane, self.low.clip_accel(accel)

    def _network_lane(self, snap: TrafficSnapshot, ends: dict[int, tuple[float, int]]) -> int | None:
        """On a network: a strategic change where its lane ends within the lookahead (per change it needs),
        else MOBIL's choice among the lanes that do not, and never away from the lane its route needs
        (None: stay). Where the strategic change is not safe yet, it drops back to find a gap, as LC2013
        adapts its speed: a car alongside at its own speed would block it to the lane's end."""
        lane = snap.by_id[EGO_ID].lane
        end, needed = ends.get(lane, (math.inf, 0))
        self.seeking_gap = False
        if needed and end <= self.lookahead * abs(needed):
            target = lane + (1 if needed > 0 else -1)
            if target in ends and self._safe_for_both(snap, target):
                return target
            self.seeking_gap = True
            return None
        decided = self.mobil.decide(snap, EGO_ID)
        if decided is None or decided not in ends or ends[decided][0] < math.inf:
            return None  # no discretionary change into a lane that does not lead on along its route
        if needed and (decided - lane) * needed < 0:
            return None
        return decided

    def _safe_for_both(self, snap: TrafficSnapshot, target: int) -> bool:
        """MOBIL's safety criterion (3) with the mandatory change's limit, for the new follower and for the
        ego itself behind its new leader: a strategic change has no incentive term to keep it from cutting
        in behind a slower car."""
        limit = self.b_safe_mandatory
        return self.mobil.is_safe(snap, EGO_ID, target, limit) and not self.mobil.brakes_behind(snap, EGO_ID, target, limit)


class CompetentDriver:
    """Keeps its lane and its start speed; a leader in its lane (or a car moving into it) that closes
    with a time to collision under ``hazard_ttc_s``, or brakes harder than ``hazard_decel_mps2``, is a
    hazard; ``perception_time_s + reaction_time_s`` later it brakes at ``max_decel_mps2`` while it still
    closes in (or is nearer than the minimum gap), then follows the leader's speed, never above its own."""

    needs_snapshot = True

    def __init__(self, config: EnvConfig, mobil: Mobil, low: EgoLowLevel):
        self.params = config.competent_driver
        self.low = low
        self.accel_limit = config.ego.accel_limit
        self.min_gap = config.min_gap_m
        self.delay_steps = round(self.params.delay_s / config.simulation.step_s)
        self.cruise_speed = 0.0
        self.hazard_step: int | None = None

    def control(self, sim: SimulationView, snap: TrafficSnapshot | None, speed: float) -> tuple[int, float]:
        if sim.step_index == 0:  # a new episode
            self.cruise_speed, self.hazard_step = speed, None
        ego = snap.by_id[EGO_ID]
        leader = snap.leader(ego.lane, ego.position, exclude=EGO_ID)
        target = self.cruise_speed
        accel = None
        if leader is not None:
            gap = snap.gap(ego, leader)
            closing = speed - leader.speed
            ttc = gap / closing if closing > 0 else float("inf")
            if self.hazard_step is None and (ttc < self.params.hazard_ttc_s or
                                             sim.traci.vehicle.getAcceleration(leader.id) < -self.params.hazard_decel_mps2):
                self.hazard_step = sim.step_index
            if self.hazard_step is not None and sim.step_index - self.hazard_step >= self.delay_steps:
                if closing > 0 or gap < self.min_gap:
                    accel = -self.params.max_decel_mps2
                target = min(target, leader.speed)
        if accel is None:
            accel = self.low.speed_accel(speed, target)
        return ego.lane, min(self.accel_limit, max(-self.params.max_decel_mps2, accel))


def make_ego_driver(config: EnvConfig, mobil: Mobil, low: EgoLowLevel) -> EgoDriver:
    if config.ego.driver == "reference":
        return ReferenceDriver(config, mobil, low)
    if config.ego.driver == "competent":
        return CompetentDriver(config, mobil, low)
    return AgentDriver(config, mobil, low)
