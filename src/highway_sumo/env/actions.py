"""The five meta-actions, the type of a policy that chooses them, and the upper level that turns one into a
target lane and speed.

Lanes are road lanes (sim/road/frame.py), counted as SUMO counts them: 0 is the rightmost, so
LANE_LEFT raises the index. FASTER and
SLOWER step along the target-speed grid. An action that cannot do anything (a lane change off the
road or during a lane change, FASTER at the top of the grid, SLOWER at its bottom, and with
``ego.lane_change_safety`` a lane change into an unsafe gap) acts as IDLE;
``action_mask`` tells which actions are meaningful.
"""

from __future__ import annotations

from enum import IntEnum
from typing import Callable

import numpy as np


class MetaAction(IntEnum):
    LANE_LEFT = 0
    IDLE = 1
    LANE_RIGHT = 2
    FASTER = 3
    SLOWER = 4


N_ACTIONS = len(MetaAction)

# Every driver, rule-based, planned or learned: (observation, info) -> a meta-action's index. The rollout layer
# drives any of them; evaluation/policy.py loads one by name or from a run folder.
Policy = Callable[[np.ndarray, dict], int]


def action_index(action) -> int:
    """A meta-action as an int in 0..4: ints and one-element integer arrays (collectors pass those); a bool, a
    float, a string or anything else is refused, as Gymnasium's Discrete refuses it."""
    value = np.asarray(action)
    if value.dtype.kind not in "iu" or value.size != 1 or not 0 <= int(value.reshape(())) < N_ACTIONS:
        raise ValueError(f"action {action!r} is not one of the integers 0..{N_ACTIONS - 1} "
                         f"({', '.join(m.name for m in MetaAction)})")
    return int(value.reshape(()))


def nearest_speed_index(grid: tuple[float, ...], speed: float) -> int:
    return int(np.argmin([abs(g - speed) for g in grid]))


class UpperLevel:
    """Holds the ego's target lane and target-speed index between meta-actions."""

    def __init__(self, lanes: int, target_speeds: tuple[float, ...]):
        self.lanes = lanes
        self.grid = target_speeds
        self.lane = 0
        self.speed_index = 0

    def reset(self, lane: int, speed: float) -> None:
        self.lane = lane
        self.speed_index = nearest_speed_index(self.grid, speed)

    @property
    def target_speed(self) -> float:
        return self.grid[self.speed_index]

    def action_mask(self, changing_lane: bool, lane: int | None = None, unsafe_lanes: frozenset[int] = frozenset(),
                    lane_bounds: tuple[int, int] | None = None) -> np.ndarray:
        """Meaningful actions with the ego in ``lane`` (default: the target lane held); a lane change
        into one of ``unsafe_lanes``, or off the lanes ``lane_bounds`` (lowest, highest: those where the ego
        is now; default all the road's), is refused."""
        lane = self.lane if lane is None else lane
        low, high = (0, self.lanes - 1) if lane_bounds is None else lane_bounds
        mask = np.ones(N_ACTIONS, dtype=bool)
        mask[MetaAction.LANE_LEFT] = not changing_lane and lane + 1 <= high and lane + 1 not in unsafe_lanes
        mask[MetaAction.LANE_RIGHT] = not changing_lane and lane - 1 >= low and lane - 1 not in unsafe_lanes
        mask[MetaAction.FASTER] = self.speed_index + 1 < len(self.grid)
        mask[MetaAction.SLOWER] = self.speed_index > 0
        return mask

    def apply(self, action: int, current_lane: int, changing_lane: bool,
              unsafe_lanes: frozenset[int] = frozenset(), lane_bounds: tuple[int, int] | None = None) -> MetaAction:
        """Update the targets; returns the action actually executed (IDLE where it was meaningless)."""
        self.lane = current_lane if not changing_lane else self.lane
        action = MetaAction(action)
        if not self.action_mask(changing_lane, unsafe_lanes=unsafe_lanes, lane_bounds=lane_bounds)[action]:
            return MetaAction.IDLE
        if action == MetaAction.LANE_LEFT:
            self.lane += 1
        elif action == MetaAction.LANE_RIGHT:
            self.lane -= 1
        elif action == MetaAction.FASTER:
            self.speed_index += 1
        elif action == MetaAction.SLOWER:
            self.speed_index -= 1
        return action
