"""A read of every vehicle's lane, position and speed at one instant, with leader/follower lookup.

"Position" is the front bumper's distance along the road: along the straight road's one edge, or
along the ego's route on a network (sim/road/network.py lines the lanes up across edges), so a gap is
``leader.position - vehicle_length - follower.position`` on either. A vehicle in the middle of a lane change
is listed in both its lanes, so nobody plans to move into the space it is sweeping.
"""

from __future__ import annotations

import bisect
from operator import attrgetter
from typing import Iterable, Mapping, NamedTuple


class VehicleState(NamedTuple):  # a NamedTuple: built 30 times a snapshot, it must be cheap
    id: str
    lane: int
    position: float
    speed: float
    desired_speed: float


_POSITION_THEN_ID = attrgetter("position", "id")


class TrafficSnapshot:
    def __init__(self, states: Iterable[VehicleState], lanes: int, vehicle_length: float,
                 also_in_lanes: Mapping[str, Iterable[int]] | None = None):
        self.vehicle_length = vehicle_length
        self.lanes = lanes
        self.by_id: dict[str, VehicleState] = {s.id: s for s in states}
        members: list[list[VehicleState]] = [[] for _ in range(lanes)]
        for s in self.by_id.values():
            members[s.lane].append(s)
        for vid, extra in (also_in_lanes or {}).items():
            for lane in extra:
                if vid in self.by_id and 0 <= lane < lanes and lane != self.by_id[vid].lane:
                    members[lane].append(self.by_id[vid])
        for m in members:
            m.sort(key=_POSITION_THEN_ID)
        self._members = members
        self._positions = [[s.position for s in m] for m in members]

    def move(self, vid: str, lane: int) -> None:
        """Record that ``vid`` now also occupies ``lane`` (a lane change just commanded)."""
        s = self.by_id[vid]
        i = bisect.bisect_left(self._positions[lane], s.position)
        self._members[lane].insert(i, s)
        self._positions[lane].insert(i, s.position)

    def leader(self, lane: int, position: float, exclude: str | None = None) -> VehicleState | None:
        """The nearest vehicle in ``lane`` whose front is ahead of ``position`` (ties count as ahead)."""
        members, positions = self._members[lane], self._positions[lane]
        i = bisect.bisect_left(positions, position)
        while i < len(members) and members[i].id == exclude:
            i += 1
        return members[i] if i < len(members) else None

    def follower(self, lane: int, position: float, exclude: str | None = None) -> VehicleState | None:
        """The nearest vehicle in ``lane`` whose front is strictly behind ``position``."""
        members, positions = self._members[lane], self._positions[lane]
        i = bisect.bisect_left(positions, position) - 1
        while i >= 0 and members[i].id == exclude:
            i -= 1
        return members[i] if i >= 0 else None

    def gap(self, follower: VehicleState, leader: VehicleState) -> float:
        """Bumper-to-bumper distance from ``follower``'s front to ``leader``'s back."""
        return leader.position - self.vehicle_length - follower.position
