"""highway-env's ContinuousAction and DiscreteAction on the SUMO ego (``action.type``); the
meta-actions (``meta``, the default and the paper's) live in env/actions.py.

- ``continuous``: a Box in [-1, 1] with one axis per control, in this order: ``longitudinal``, an
  acceleration mapped linearly onto ``acceleration_range_mps2`` (and bounded by ``ego.accel_limit``)
  and held for the policy period; ``lateral``, a lane-change intent: above 1/3 a lane change to the
  left, below -1/3 to the right, carried out by SUMO's lane change as a meta-action's is (so it obeys
  the same rules: one at a time, on the road, ``ego.lane_change_safety``). Without
  ``longitudinal`` the ego holds its speed.
- ``discrete``: Discrete(``actions_per_axis`` ** axes), each index one point of the grid of evenly
  spaced values from -1 to 1 per axis, in ``itertools.product`` order, as highway-env's
  DiscreteAction quantises its ContinuousAction.

The meta-action each step amounts to (a lane change started, a speed change of more than
0.5 m/s, or IDLE) is what ``info["action"]`` reports, as for the built-in drivers.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np
from gymnasium import spaces

from highway_sumo.config import EnvConfig
from highway_sumo.env.actions import MetaAction

LANE_CHANGE_THRESHOLD = 1.0 / 3.0  # highway-env's lateral axis split in three: right, keep, left


@dataclass(frozen=True)
class Command:
    acceleration: float  # m/s2, before the ego's control range bounds it
    lane_action: MetaAction  # LANE_LEFT, IDLE or LANE_RIGHT


class AccelerationActions:
    """The action space and decoding of ``action.type`` continuous or discrete."""

    def __init__(self, config: EnvConfig):
        a = config.action
        self.longitudinal, self.lateral = a.longitudinal, a.lateral
        self.low, self.high = a.acceleration_range_mps2
        self.axes = int(a.longitudinal) + int(a.lateral)
        self.discrete = a.type == "discrete"
        if self.discrete:
            levels = np.linspace(-1.0, 1.0, a.actions_per_axis)
            self.grid = [np.asarray(point) for point in itertools.product(levels, repeat=self.axes)]
            self.space: spaces.Space = spaces.Discrete(len(self.grid))
        else:
            self.space = spaces.Box(low=-1.0, high=1.0, shape=(self.axes,), dtype=np.float32)

    def vector(self, action) -> np.ndarray:
        """The action as axis values in [-1, 1]; one clear ValueError for anything else."""
        if self.discrete:
            value = np.asarray(action)
            if value.dtype.kind not in "iu" or value.size != 1 or not 0 <= int(value.reshape(())) < len(self.grid):
                raise ValueError(f"action {action!r} is not one of the integers 0..{len(self.grid) - 1}")
            return self.grid[int(value.reshape(()))]
        try:
            value = np.asarray(action, dtype=np.float64).reshape(self.axes)
        except (TypeError, ValueError):
            raise ValueError(f"action {action!r} is not an array of {self.axes} numbers in [-1, 1]") from None
        if not np.isfinite(value).all():
            raise ValueError(f"action {action!r} holds a value that is not finite")
        return np.clip(value, -1.0, 1.0)  # as highway-env's ContinuousAction clips

    def decode(self, action) -> Command:
        vector = self.vector(action)
        acceleration, axis = 0.0, 0
        if self.longitudinal:
            acceleration = self.low + (float(vector[0]) + 1.0) / 2.0 * (self.high - self.low)
            axis = 1
        lane_action = MetaAction.IDLE
        if self.lateral:
            if vector[axis] > LANE_CHANGE_THRESHOLD:
                lane_action = MetaAction.LANE_LEFT
            elif vector[axis] < -LANE_CHANGE_THRESHOLD:
                lane_action = MetaAction.LANE_RIGHT
        return Command(acceleration, lane_action)
