"""What a critical scenario is judged on, measured at every simulation step (``measure_safety``).

For the ego: the smallest time to collision and bumper gap to the vehicle ahead of it (in its lane,
and in the lane it is moving to; a car moving into the ego's lane counts from the start of its lane
change), and its hardest braking. For the others: the hardest braking of the vehicle the ego moved
in front of, over ``safety_metrics.forced_braking_window_s`` after each ego lane change started,
counted as the lesser of its actual braking and the braking IDM says the ego asks of it, while the
ego is what it brakes for (IDM behind the ego asks for less than behind the next car ahead):
braking it does anyway, for a slower car or its own lane change, is not the ego's doing (UN R157
5.2.5: an ALKS lane change must not force the approaching vehicle to brake hard). Behind the ego, at
every step: the braking it asks of the follower in the lanes it occupies (the lesser of the
follower's braking and IDM's, as above; in the target lane only outside the forced-braking window,
which counts it already), and the rear time to collision (the follower closing in on the ego): a
driver that brakes for nothing, or crawls, endangers the traffic behind it. Comfort: the ego's
hardest jerk, its acceleration's change over ``safety_metrics.jerk_window_s``. At a collision: who
was at fault, where the kinematics tell (see :func:`collision_fault`).
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import asdict, dataclass

from highway_sumo.config import EnvConfig
from highway_sumo.sim.idm import Idm
from highway_sumo.sim.sumo_files import EGO_ID
from highway_sumo.sim.snapshot import TrafficSnapshot, VehicleState


@dataclass
class SafetyRecord:
    min_ttc_s: float = math.inf  # inf: never closed in on anyone
    min_gap_m: float = math.inf  # to the vehicle ahead; inf: nobody ahead
    ego_max_braking_mps2: float = 0.0  # positive: the hardest deceleration
    forced_braking_mps2: float = 0.0  # positive: the hardest braking of a vehicle the ego moved in front of
    rear_braking_mps2: float = 0.0  # positive: the hardest braking the ego asked of the vehicle behind it
    min_rear_ttc_s: float = math.inf  # of the vehicle behind the ego closing in on it; inf: never
    max_jerk_mps3: float = 0.0  # the ego's, over jerk_window_s
    fault: str = ""  # at an ego collision: "ego", "other" or "unclear"; "" without one

    def as_dict(self) -> dict:
        return asdict(self)


def collision_fault(kind: str, ego_is_collider: bool, ego_changed_lane: bool, partner_changed_lane: bool) -> str:
    """Who caused an ego collision. Rear-end ("collision"): the one who ran into the other, unless the
    other had just changed lane in front of it (within ``fault_window_s``). Any other kind (side): the
    one who had just changed lane; both or neither: unclear."""
    if kind == "collision":
        if ego_is_collider:
            return "other" if partner_changed_lane and not ego_changed_lane else "ego"
        return "ego" if ego_changed_lane and not partner_changed_lane else "other"
    if ego_changed_lane != partner_changed_lane:
        return "ego" if ego_changed_lane else "other"
    return "unclear"


class SafetyMonitor:
    def __init__(self, config: EnvConfig, idm: Idm, forced_braking_only: bool = False):
        """``forced_braking_only``: measure the braking forced on others alone (a training cost)."""
        self.idm = idm
        self.forced_braking_only = forced_braking_only
        self.dt = config.simulation.step_s
        self.window_steps = round(config.safety_metrics.forced_braking_window_s / self.dt)
        self.fault_steps = round(config.safety_metrics.fault_window_s / self.dt)
        self.jerk_steps = max(1, round(config.safety_metrics.jerk_window_s / self.dt))
        self.reset()

    def new_record(self) -> None:
        """Measure from now on only (the look-ahead planner's horizon), the kinematics read so far kept."""
        self.record = SafetyRecord()

    def reset(self) -> None:
        self.record = SafetyRecord()
        self._last_speed: float | None = None
        self._accelerations: deque[float] = deque(maxlen=self.jerk_steps + 1)  # the ego's, one a step

    def observe(self, snap: TrafficSnapshot, step: int, vehicle, ego_target_lane: int | None,
                ego_lane_changes: list[tuple[int, int]]) -> None:
        """After simulation step ``step``: ``snap`` the vehicles now, ``vehicle`` SUMO's vehicle domain,
        ``ego_target_lane`` the lane the ego is moving to (None: it keeps its lane), ``ego_lane_changes``
        the (start step, target lane) of each lane change the ego began."""
        r, ego = self.record, snap.by_id[EGO_ID]
        if self.forced_braking_only:
            self._observe_forced_braking(snap, step, vehicle, ego, ego_lane_changes)
            return
        if self._last_speed is not None:
            accel = (ego.speed - self._last_speed) / self.dt
            r.ego_max_braking_mps2 = max(r.ego_max_braking_mps2, -accel)
            self._accelerations.append(accel)
            if len(self._accelerations) > self.jerk_steps:
                jerk = abs(accel - self._accelerations[0]) / (self.jerk_steps * self.dt)
                r.max_jerk_mps3 = max(r.max_jerk_mps3, jerk)
        self._last_speed = ego.speed
        lanes = {ego.lane} | ({ego_target_lane} if ego_target_lane is not None else set())
        self._observe_behind(snap, step, vehicle, ego, lanes, ego_lane_changes)
        for lane in lanes:
            leader = snap.leader(lane, ego.position, exclude=EGO_ID)
            if leader is None:
                continue
            gap = snap.gap(ego, leader)
            if gap < 0:
                continue  # side by side: a lateral conflict, which a collision reports
            r.min_gap_m = min(r.min_gap_m, gap)
            closing = ego.speed - leader.speed
            if closing > 0:
                r.min_ttc_s = min(r.min_ttc_s, gap / closing)
        self._observe_forced_braking(snap, step, vehicle, ego, ego_lane_changes)

    def _observe_behind(self, snap: TrafficSnapshot, step: int, vehicle, ego: VehicleState, lanes: set[int],
                        ego_lane_changes: list[tuple[int, int]]) -> None:
        r = self.record
        forced = {lane for start, lane in ego_lane_changes if step - start <= self.window_steps}
        for lane in lanes:
            follower = snap.follower(lane, ego.position, exclude=EGO_ID)
            if follower is None:
                continue
            gap = snap.gap(follower, ego)
            if gap < 0:
                continue  # side by side
            closing = follower.speed - ego.speed
            if closing > 0:
                r.min_rear_ttc_s = min(r.min_rear_ttc_s, gap / closing)
            if lane not in forced:  # there it is forced braking, counted as such
                asked = self._braking_asked_by_ego(snap, follower, ego, lane)
                if asked > r.rear_braking_mps2:
                    r.rear_braking_mps2 = max(r.rear_braking_mps2, min(asked, -vehicle.getAcceleration(follower.id)))

    def in_window(self, step: int, ego_lane_changes: list[tuple[int, int]]) -> bool:
        """Whether an ego lane change began within the forced-braking window before ``step``."""
        return any(step - start <= self.window_steps for start, _ in ego_lane_changes)

    def _observe_forced_braking(self, snap: TrafficSnapshot, step: int, vehicle, ego: VehicleState,
                                ego_lane_changes: list[tuple[int, int]]) -> None:
        r = self.record
        for start, lane in ego_lane_changes:
            if step - start > self.window_steps:
                continue
            follower = snap.follower(lane, ego.position, exclude=EGO_ID)
            if follower is not None:
                asked = self._braking_asked_by_ego(snap, follower, ego, lane)
                r.forced_braking_mps2 = max(r.forced_braking_mps2, min(asked, -vehicle.getAcceleration(follower.id)))

    def _braking_asked_by_ego(self, snap: TrafficSnapshot, follower: VehicleState, ego: VehicleState,
                              lane: int) -> float:
        """The braking IDM asks of ``follower`` behind the ego (0 where it asks none, or where the next
        vehicle ahead in ``lane`` asks more: then the ego is not what it brakes for)."""
        behind_ego = self.idm.acceleration(follower.speed, follower.desired_speed, snap.gap(follower, ego), ego.speed)
        nxt = snap.leader(lane, ego.position + 1e-6, exclude=EGO_ID)
        if nxt is not None and nxt.id != follower.id:
            behind_next = self.idm.acceleration(follower.speed, follower.desired_speed, snap.gap(follower, nxt),
                                                nxt.speed)
            if behind_next <= behind_ego:
                return 0.0
        return max(0.0, -behind_ego)

    def collided(self, kind: str, ego_is_collider: bool, step: int, ego_lane_changes: list[tuple[int, int]],
                 partner_lane_changes: list[tuple[int, int]]) -> None:
        """At an ego collision; the lane changes as (start step, target lane), the ego's and the partner's."""
        def recent(changes: list[tuple[int, int]]) -> bool:
            return any(step - start <= self.fault_steps for start, _ in changes)

        self.record.min_gap_m = min(self.record.min_gap_m, 0.0)
        self.record.min_ttc_s = 0.0
        self.record.fault = collision_fault(kind, ego_is_collider, recent(ego_lane_changes),
                                            recent(partner_lane_changes))
