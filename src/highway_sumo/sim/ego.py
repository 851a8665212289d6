"""The ego's lower-level controller, eq. (5)-(7), run at every simulation step.

Longitudinal: a = Kp (v_target - v), clipped to [-a_lim, a_lim] (eq. 21), integrated into the
speed SUMO is told to drive next step. SUMO's own safety is off for the ego (speed mode 0,
lane-change mode 0), so it can really crash.

Lateral: SUMO's lane-change maneuver of ``--lanechange.duration`` seconds moves the ego sideways
across the lane at a constant rate and ends centred in the target lane; this stands in for the
paper's P control of lateral position and heading (eq. 6-7) and keeps SUMO's lane bookkeeping
(and side-collision detection) exact. A maneuver, once begun, runs to its end.
"""

from __future__ import annotations

from dataclasses import dataclass

from highway_sumo.config import EnvConfig

SPEED_MODE_NO_CHECKS = 0  # SUMO does not keep the ego safe
LANE_CHANGE_MODE_NO_CHECKS = 0  # commanded lane changes ignore other vehicles


@dataclass
class LaneChange:
    from_lane: int
    to_lane: int
    end_step: int


class EgoLowLevel:
    def __init__(self, config: EnvConfig):
        self.gain = config.ego.speed_gain
        self.accel_limit = config.ego.accel_limit
        self.max_speed = config.ego.max_speed_mps
        self.dt = config.simulation.step_s

    def clip_accel(self, accel: float) -> float:
        return min(self.accel_limit, max(-self.accel_limit, accel))

    def speed_accel(self, speed: float, target_speed: float) -> float:
        """Eq. (5), clipped to the control range."""
        return self.clip_accel(self.gain * (target_speed - speed))

    def next_speed(self, speed: float, accel: float) -> float:
        return min(self.max_speed, max(0.0, speed + accel * self.dt))
