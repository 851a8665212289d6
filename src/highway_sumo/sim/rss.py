"""Mobileye's RSS safe longitudinal distance, with R157's numbers (``safety_layer`` in the config): the
safety layer of the lower level (``ego.longitudinal_safety: rss``, ``ego.lane_change_safety:
mobil_and_rss``).

A rear car at v_r behind a front car at v_f is safe while the bumper gap holds

    d_min = v_r rho + v_r^2 / (2 b_rear) - v_f^2 / (2 b_front) + s_0     (at least s_0),

rho the response time, b_rear the braking the rear car commits to, b_front the hardest the front car
may brake (Shalev-Shwartz et al. 2017, with the acceleration during the response time left out: the
layer caps the ego's speed at every 50 ms step, so it does not accelerate into the gap). The safe
speed is the largest v_r for which d_min fits in the gap. Unlike IDM's 1.5 s comfort gap this is a
bound for safety only: at equal speeds it asks for rho seconds plus what the braking limits differ by.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from highway_sumo.config import EnvConfig


@dataclass(frozen=True)
class Rss:
    response_time_s: float
    rear_braking_mps2: float
    front_braking_mps2: float
    min_gap_m: float

    @classmethod
    def of(cls, config: EnvConfig) -> "Rss":
        p = config.safety_layer
        return cls(p.response_time_s, p.ego_braking_mps2, p.other_braking_mps2, p.min_gap_m)

    def distance(self, rear_speed: float, front_speed: float, rear_braking: float | None = None) -> float:
        """d_min for a rear car at ``rear_speed`` behind a front car at ``front_speed``; ``rear_braking`` (default
        the ego's) for another rear car."""
        b_rear = self.rear_braking_mps2 if rear_braking is None else rear_braking
        d = (rear_speed * self.response_time_s + rear_speed * rear_speed / (2.0 * b_rear)
             - front_speed * front_speed / (2.0 * self.front_braking_mps2))
        return self.min_gap_m + max(d, 0.0)

    def cut_in_safe_speed(self, gap: float, front_speed: float) -> float:
        """The largest ego speed from which, braking at the committed braking from now, it matches a car
        ``gap`` ahead in the next lane at ``front_speed`` before coming nearer than the standstill gap: what a
        cut-in of that car now would ask (the layer reacts within a step, so no response time)."""
        room = max(gap - self.min_gap_m, 0.0)
        return front_speed + math.sqrt(2.0 * self.rear_braking_mps2 * room)

    def safe_speed(self, gap: float, front_speed: float) -> float:
        """The largest ego speed whose d_min fits in ``gap`` (0 where even a standstill does not)."""
        room = gap - self.min_gap_m + front_speed * front_speed / (2.0 * self.front_braking_mps2)
        if room <= 0:
            return 0.0
        b, rho = self.rear_braking_mps2, self.response_time_s
        # v^2 / (2 b) + v rho - room = 0
        return b * (-rho + math.sqrt(rho * rho + 2.0 * room / b))
