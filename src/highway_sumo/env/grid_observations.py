"""highway-env's two grid observations, on the SUMO road: OccupancyGrid and TimeToCollision.

Both follow highway-env 1.12's definitions (highway_env/envs/common/observation.py), so that a
policy or a pipeline written for them reads the same numbers here. Axes as there: along the road
(positive ahead), then across it (positive to the right; SUMO counts lanes from the right).

**OccupancyGrid** (``observation.type: occupancy_grid``): shape (layers, cells along, cells across),
by default (4, 11, 11): 5 m cells from -27.5 to 27.5 m around the ego. Every vehicle, the ego
included (at the centre), writes its layers into the cell of its front bumper's offset from the
ego's; the ego wins its own cell. Layers: ``presence`` 1; ``vx``, ``vy`` its speed relative to the
ego's / ``grid_v_scale_mps`` (80 m/s, highway-env's range), clipped to [-1, 1]; ``on_road`` 1 in
every cell crossed by a lane's centre line within the road's length.

**TimeToCollision** (``observation.type: time_to_collision``): shape (3, 3, horizon / policy
period), by default (3, 3, 10): for the ego's target speed one step down, as it is and one step up
(the ends of the grid repeated), and for the lanes left, own and right (off the road: 1), the
predicted collision with each other vehicle at constant speeds, quantised into the policy-step
cells of the horizon: 1 where the fronts would meet, 0.5 where they would be a car's length apart.
"""

from __future__ import annotations

import math

import numpy as np
from gymnasium import spaces

from highway_sumo.config import EnvConfig
from highway_sumo.sim.road.frame import StraightRoad, lanes_present
from highway_sumo.sim.vehicle_table import VehicleTable


class OccupancyGridObserver:
    def __init__(self, config: EnvConfig, road=None):
        """``road``: the simulation's road frame (sim/road/frame.py; default the straight road's)."""
        self.config = config
        self.road = road or StraightRoad(config)
        obs = config.observation
        self.size = np.asarray(obs.grid_size_m, dtype=np.float64)
        self.step = np.asarray(obs.grid_step_m, dtype=np.float64)
        cells = np.floor((self.size[:, 1] - self.size[:, 0]) / self.step).astype(int)
        self.shape = (len(obs.grid_features), int(cells[0]), int(cells[1]))
        self.space = spaces.Box(low=-1.0, high=1.0, shape=self.shape, dtype=np.float32)

    def cell(self, dx: np.ndarray, dy: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The cell indices of offsets ``dx`` (ahead) and ``dy`` (to the right) from the ego."""
        return (np.floor((dx - self.size[0, 0]) / self.step[0]).astype(int),
                np.floor((dy - self.size[1, 0]) / self.step[1]).astype(int))

    def observe(self, table: VehicleTable, ego_start: float, speed_index: int = 0) -> np.ndarray:
        obs = self.config.observation
        grid = np.zeros(self.shape, dtype=np.float32)
        dx = table.x - table.x[0]
        dy = -(table.lateral - table.lateral[0])  # positive to the right, as highway-env's y
        i, j = self.cell(dx, dy)
        inside = (i >= 0) & (i < self.shape[1]) & (j >= 0) & (j < self.shape[2])
        values = {"presence": np.ones(len(dx)),
                  "vx": np.clip((table.vx - table.vx[0]) / obs.grid_v_scale_mps, -1.0, 1.0),
                  "vy": np.clip(-(table.vy - table.vy[0]) / obs.grid_v_scale_mps, -1.0, 1.0)}
        order = np.flatnonzero(inside)[::-1]  # the ego (row 0) written last, so it wins its cell
        for layer, feature in enumerate(obs.grid_features):
            if feature == "on_road":
                self._fill_road(grid[layer], table)
            else:
                grid[layer, i[order], j[order]] = values[feature][order]
        return grid

    def _fill_road(self, layer: np.ndarray, table: VehicleTable) -> None:
        lanes = self.road.lanes
        centres = np.arange(lanes) * self.config.road.lane_width_m  # lateral position of each lane's centre
        _, rows = self.cell(np.zeros(lanes), -(centres - table.lateral[0]))
        starts = table.x[0] + self.size[0, 0] + np.arange(self.shape[1]) * self.step[0]  # each column's back
        for lane, j in enumerate(rows):
            if 0 <= j < self.shape[2]:
                layer[lanes_present(self.road, lane, starts, starts + self.step[0]), j] = 1.0


class TimeToCollisionObserver:
    SPEEDS = 3  # the target speed one step down, as it is, one step up
    LANES = 3  # left, own, right

    def __init__(self, config: EnvConfig, road=None):
        """``road``: the simulation's road frame (sim/road/frame.py; default the straight road's)."""
        self.config = config
        self.lanes = (road or StraightRoad(config)).lanes
        self.period = config.simulation.policy_period_s
        self.cells = int(config.observation.ttc_horizon_s / self.period)  # >= 1 (EnvConfig checks)
        self.shape = (self.SPEEDS, self.LANES, self.cells)
        self.space = spaces.Box(low=0.0, high=1.0, shape=self.shape, dtype=np.float32)

    def full_grid(self, table: VehicleTable) -> np.ndarray:
        """highway-env's compute_ttc_grid: (target speeds, lanes counted from the left, time cells)."""
        speeds = self.config.ego.target_speeds_mps
        lanes = self.lanes
        margin = self.config.vehicle.length_m  # half a car each
        grid = np.zeros((len(speeds), lanes, self.cells))
        for s, ego_speed in enumerate(speeds):
            for k in range(1, len(table.ids)):
                if ego_speed == table.vx[k]:
                    continue
                closing = _not_zero(ego_speed - float(table.vx[k]))
                lane = lanes - 1 - int(table.lane[k])  # highway-env's index: 0 the leftmost
                for offset, cost in ((0.0, 1.0), (-margin, 0.5), (margin, 0.5)):
                    ttc = (float(table.x[k] - table.x[0]) + offset) / closing
                    if ttc < 0:
                        continue
                    for t in {int(ttc / self.period), int(math.ceil(ttc / self.period))}:
                        if 0 <= t < self.cells:
                            grid[s, lane, t] = max(grid[s, lane, t], cost)
        return grid

    def observe(self, table: VehicleTable, ego_start: float, speed_index: int = 0) -> np.ndarray:
        grid = self.full_grid(table)
        lanes = grid.shape[1]
        ego_lane = lanes - 1 - int(table.lane[0])
        padded = np.concatenate([np.ones_like(grid), grid, np.ones_like(grid)], axis=1)  # off the road: 1
        around = padded[:, lanes + ego_lane - 1: lanes + ego_lane + 2]
        rows = np.clip(np.arange(speed_index - 1, speed_index + 2), 0, grid.shape[0] - 1)
        return around[rows].astype(np.float32)


def _not_zero(x: float, eps: float = 1e-2) -> float:
    """highway-env's utils.not_zero."""
    if abs(x) > eps:
        return x
    return eps if x >= 0 else -eps
