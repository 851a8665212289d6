"""The ego's lower-level controller, eq. (5)-(7), run at every simulation step.

Longitudinal: a = Kp (v_target - v), clipped to [-a_lim, a_lim] (eq. 21, the comfort bound),
integrated into the speed SUMO is told to drive next step. What brakes for safety (the lower level's
``longitudinal_safety``, the reference model's IDM, the competent driver) may brake harder, up to the
car's physical limit ``ego.max_braking_mps2`` (emergency braking). SUMO's own safety is off for the ego (speed mode 0,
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
    start_step: int = 0

    def progress(self, step: int) -> float:
        """The share of the lateral movement done after ``step`` (SUMO moves sideways at a constant rate)."""
        span = self.end_step - self.start_step
        return 1.0 if span <= 0 else min(1.0, max(0.0, (step - self.start_step) / span))


class EgoLowLevel:
    def __init__(self, config: EnvConfig):
        self.gain = config.ego.speed_gain
        self.accel_limit = config.ego.accel_limit
        self.max_braking = config.ego.max_braking_mps2
        self.max_speed = config.ego.max_speed_mps
        self.dt = config.simulation.step_s

    def clip_accel(self, accel: float) -> float:
        """Within the comfort bound of eq. (21)."""
        return min(self.accel_limit, max(-self.accel_limit, accel))

    def clip_emergency(self, accel: float) -> float:
        """Within what the car can do: braking up to ``ego.max_braking_mps2``, accelerating up to the comfort
        bound."""
        return min(self.accel_limit, max(-self.max_braking, accel))

    def speed_accel(self, speed: float, target_speed: float) -> float:
        """Eq. (5), clipped to the control range."""
        return self.clip_accel(self.gain * (target_speed - speed))

    def next_speed(self, speed: float, accel: float) -> float:
        return min(self.max_speed, max(0.0, speed + accel * self.dt))
