"""MOBIL lane-change decisions, eq. (3)-(4), evaluated with IDM over a traffic snapshot.

For vehicle c moving from its lane to an adjacent one (o: old follower, n: new follower):
- safety (3): n's IDM acceleration behind c must stay >= -b_safe, and c must fit in the gap;
- incentive (4): (a_c_new - a_c_old) + z [(a_n_new - a_n_old) + (a_o_new - a_o_old)] > a_th.
Of the adjacent lanes that pass both, the one with the larger incentive wins.
"""

from __future__ import annotations

from highway_sumo.config import EnvConfig
from highway_sumo.sim.idm import Idm
from highway_sumo.sim.snapshot import TrafficSnapshot, VehicleState


class Mobil:
    def __init__(self, config: EnvConfig, idm: Idm):
        """The traffic's MOBIL (``mobil`` of the config); :meth:`for_reference_ego` for the ego's own."""
        self.idm = idm
        self.own_idm = idm  # the deciding car's own IDM: its gain and its braking behind a new leader
        self.own_desired_speed: float | None = None  # the deciding car's v0 (None: the snapshot's)
        self.politeness = config.mobil.politeness
        self.b_safe = config.mobil.b_safe
        self.a_threshold = config.mobil.a_threshold

    @classmethod
    def for_reference_ego(cls, config: EnvConfig, idm: Idm) -> "Mobil":
        """MOBIL for the reference model's ego with ``reference_driver``'s parameters where set (the others
        the traffic's): its own IDM, desired speed, politeness, threshold and safe braking; the other cars'
        reactions stay the traffic's IDM."""
        mobil, own = cls(config, idm), config.reference_driver
        if own.changes_idm:
            mobil.own_idm = Idm.with_parameters(
                own.a_max if own.a_max is not None else config.idm.a_max,
                own.b if own.b is not None else config.idm.b,
                own.time_headway_s if own.time_headway_s is not None else config.idm.time_headway_s,
                own.min_gap_m if own.min_gap_m is not None else config.min_gap_m, config.idm.delta)
        mobil.own_desired_speed = own.desired_speed_mps
        mobil.politeness = own.politeness if own.politeness is not None else mobil.politeness
        mobil.b_safe = own.b_safe if own.b_safe is not None else mobil.b_safe
        mobil.a_threshold = own.a_threshold if own.a_threshold is not None else mobil.a_threshold
        return mobil

    def own_accel(self, snap: TrafficSnapshot, c: VehicleState, leader: VehicleState | None) -> float:
        """The deciding car ``c``'s own IDM acceleration behind ``leader`` (None: a free road)."""
        v0 = c.desired_speed if self.own_desired_speed is None else self.own_desired_speed
        if leader is None:
            return self.own_idm.acceleration(c.speed, v0)
        gap = leader.position - snap.vehicle_length - c.position
        return self.own_idm.acceleration(c.speed, v0, gap, leader.speed)

    def follow_accel(self, snap: TrafficSnapshot, follower: VehicleState | None, leader: VehicleState | None) -> float:
        if follower is None:
            return 0.0
        if leader is None:
            return self.idm.acceleration(follower.speed, follower.desired_speed)
        gap = leader.position - snap.vehicle_length - follower.position  # snap.gap, without the call
        return self.idm.acceleration(follower.speed, follower.desired_speed, gap, leader.speed)

    def _safe_accel(self, snap: TrafficSnapshot, c: VehicleState, new_leader: VehicleState | None,
                    new_follower: VehicleState | None, b_safe: float | None = None) -> float | None:
        """Safety (3): the new follower's IDM acceleration behind ``c``, or None where ``c`` does not
        fit in the gap or that follower would brake harder than ``b_safe`` (default mobil.b_safe)."""
        if new_leader is not None and snap.gap(c, new_leader) <= 0:
            return None
        if new_follower is not None and snap.gap(new_follower, c) <= 0:
            return None
        a_n_new = self.follow_accel(snap, new_follower, c)
        return None if a_n_new < -(self.b_safe if b_safe is None else b_safe) else a_n_new

    def is_safe(self, snap: TrafficSnapshot, vid: str, target_lane: int, b_safe: float | None = None) -> bool:
        """Whether safety (3) allows ``vid`` to move to ``target_lane`` now (with ``b_safe`` instead of
        mobil.b_safe where given: a mandatory change's limit)."""
        c = snap.by_id[vid]
        new_leader = snap.leader(target_lane, c.position, exclude=vid)
        new_follower = snap.follower(target_lane, c.position, exclude=vid)
        return self._safe_accel(snap, c, new_leader, new_follower, b_safe) is not None

    def brakes_behind(self, snap: TrafficSnapshot, vid: str, target_lane: int, b_safe: float | None = None) -> bool:
        """Whether ``vid`` itself would brake harder than ``b_safe`` (default mobil.b_safe) behind its new
        leader in ``target_lane``."""
        c = snap.by_id[vid]
        limit = self.b_safe if b_safe is None else b_safe
        return self.own_accel(snap, c, snap.leader(target_lane, c.position, exclude=vid)) < -limit

    def _own_lane(self, snap: TrafficSnapshot, c: VehicleState) -> tuple[float, float, float]:
        """What the incentive reads of ``c``'s own lane, the same for either target: c's acceleration behind
        its leader there, and its old follower's behind that leader and behind c."""
        old_leader = snap.leader(c.lane, c.position, exclude=c.id)
        old_follower = snap.follower(c.lane, c.position, exclude=c.id)
        return (self.own_accel(snap, c, old_leader), self.follow_accel(snap, old_follower, old_leader),
                self.follow_accel(snap, old_follower, c))

    def _incentive(self, snap: TrafficSnapshot, c: VehicleState, target_lane: int,
                   own_lane: list[tuple[float, float, float]]) -> float | None:
        """:meth:`incentive`; ``own_lane`` holds :meth:`_own_lane` once computed (empty before)."""
        new_leader = snap.leader(target_lane, c.position, exclude=c.id)
        new_follower = snap.follower(target_lane, c.position, exclude=c.id)
        a_n_new = self._safe_accel(snap, c, new_leader, new_follower)
        if a_n_new is None:
            return None
        if not own_lane:
            own_lane.append(self._own_lane(snap, c))
        a_c_old, a_o_new, a_o_old = own_lane[0]
        gain_self = self.own_accel(snap, c, new_leader) - a_c_old
        gain_new = a_n_new - self.follow_accel(snap, new_follower, new_leader)
        gain_old = a_o_new - a_o_old
        return gain_self + self.politeness * (gain_new + gain_old)

    def incentive(self, snap: TrafficSnapshot, vid: str, target_lane: int) -> float | None:
        """The incentive (4) of moving ``vid`` to ``target_lane``, or None where safety (3) forbids it."""
        return self._incentive(snap, snap.by_id[vid], target_lane, [])

    def decide(self, snap: TrafficSnapshot, vid: str) -> int | None:
        """The lane MOBIL sends ``vid`` to, or None to stay."""
        c = snap.by_id[vid]
        best, best_gain, own_lane = None, self.a_threshold, []
        for target in (c.lane + 1, c.lane - 1):
            if 0 <= target < snap.lanes:
                gain = self._incentive(snap, c, target, own_lane)
                if gain is not None and gain > best_gain:
                    best, best_gain = target, gain
        return best
