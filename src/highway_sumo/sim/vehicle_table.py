"""Every vehicle's kinematics at one instant, in the road's coordinates, seen from one car (row 0): what the
observation, the reward and the pictures read (``HighwaySimulation.vehicle_table``)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np


@dataclass(frozen=True)
class VehicleTable:
    """Every vehicle's kinematics at one instant; row 0 is the ego."""

    ids: list[str]
    x: np.ndarray  # along the road, front bumper
    lateral: np.ndarray  # from the centre of lane 0, positive to the left
    vx: np.ndarray
    vy: np.ndarray
    lane: np.ndarray
    # a network's: for each road lane of the ego's edge, how far ahead of the ego it goes on along the
    # ego's route (a lane not listed: as far as the route, or not beside the ego)
    lane_end: dict[int, float] = field(default_factory=dict)

    def _ego_leader(self) -> int | None:
        """The row of the nearest vehicle ahead of the ego in its lane (None: nobody)."""
        ahead = np.flatnonzero((self.lane[1:] == self.lane[0]) & (self.x[1:] > self.x[0])) + 1
        return int(ahead[np.argmin(self.x[ahead])]) if ahead.size else None

    def ego_time_gap(self, vehicle_length: float) -> float:
        """Bumper gap to the nearest leader in the ego's lane over the ego's speed (inf: none)."""
        leader = self._ego_leader()
        if leader is None:
            return math.inf
        gap = float(self.x[leader]) - vehicle_length - float(self.x[0])
        return max(gap, 0.0) / max(float(self.vx[0]), 0.1)

    def ego_time_to_collision(self, vehicle_length: float) -> float:
        """Bumper gap to the nearest leader in the ego's lane over the speed the ego closes in on it
        with (inf: none, or not closing in)."""
        leader = self._ego_leader()
        if leader is None:
            return math.inf
        closing = float(self.vx[0]) - float(self.vx[leader])
        if closing <= 0:
            return math.inf
        return max(float(self.x[leader]) - vehicle_length - float(self.x[0]), 0.0) / closing

    def follower_time_gap(self, vehicle_length: float) -> float:
        """Bumper gap from the nearest follower in the ego's lane to the ego, over the follower's
        speed (inf: none)."""
        behind = np.flatnonzero((self.lane[1:] == self.lane[0]) & (self.x[1:] <= self.x[0])) + 1
        if behind.size == 0:
            return math.inf
        nearest = behind[np.argmax(self.x[behind])]
        gap = float(self.x[0]) - vehicle_length - float(self.x[nearest])
        return max(gap, 0.0) / max(float(self.vx[nearest]), 0.1)
