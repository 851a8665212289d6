"""The IDM acceleration, eq. (1)-(2), as SUMO's carFollowModel="IDM" evaluates it.

SUMO moves the surrounding cars with its own IDM; this function is the same formula in Python,
used where our code needs IDM for a state SUMO is not in: MOBIL's hypothetical gaps, and the
ego when the reference model drives it. As in SUMO, the dynamic part of the desired gap is
clipped at zero, and ``gap`` is bumper to bumper.
"""

from __future__ import annotations

import math

from highway_sumo.config import EnvConfig

FREE_ROAD_GAP = 1e6  # "no leader": a gap so large that the interaction term vanishes


class Idm:
    def __init__(self, config: EnvConfig):
        """The traffic's IDM (``idm`` of the config); :meth:`with_parameters` for another driver's."""
        idm = config.idm
        self._set(idm.a_max, idm.b, idm.time_headway_s, config.min_gap_m, idm.delta)

    @classmethod
    def with_parameters(cls, a_max: float, b: float, time_headway: float, min_gap: float, delta: float) -> "Idm":
        idm = cls.__new__(cls)
        idm._set(a_max, b, time_headway, min_gap, delta)
        return idm

    def _set(self, a_max: float, b: float, time_headway: float, min_gap: float, delta: float) -> None:
        self.a_max = a_max
        self.delta = delta
        self.time_headway = time_headway
        self.min_gap = min_gap
        self.two_sqrt_ab = 2.0 * math.sqrt(a_max * b)

    # MOBIL evaluates these ~100 times a policy step: conditional expressions instead of max(), which
    # pick the same value (max(a, b) is b only where b > a) without a call.
    def desired_gap(self, speed: float, leader_speed: float) -> float:
        """d_tar of eq. (2), bumper to bumper."""
        dynamic = speed * self.time_headway + speed * (speed - leader_speed) / self.two_sqrt_ab
        return self.min_gap + (dynamic if dynamic > 0.0 else 0.0)

    def acceleration(self, speed: float, desired_speed: float, gap: float = FREE_ROAD_GAP,
                     leader_speed: float = 0.0) -> float:
        """Eq. (1): a = a_max [1 - (v / v_tar)^delta - (d_tar / gap)^2]."""
        free = (speed / (1e-9 if 1e-9 > desired_speed else desired_speed)) ** self.delta
        if gap >= FREE_ROAD_GAP:
            return self.a_max * (1.0 - free)
        gap = 1e-6 if 1e-6 > gap else gap
        return self.a_max * (1.0 - free - (self.desired_gap(speed, leader_speed) / gap) ** 2)

    def gap_for_acceleration(self, speed: float, desired_speed: float, leader_speed: float, accel: float) -> float:
        """The bumper gap at which eq. (1) gives ``accel`` (< the free-road acceleration)."""
        free = (speed / max(desired_speed, 1e-9)) ** self.delta
        room = 1.0 - free - accel / self.a_max
        return self.desired_gap(speed, leader_speed) / math.sqrt(max(room, 1e-12))
