"""The observation: a fixed-shape float32 array, one row per vehicle, one column per feature.

Row 0 is the ego, in absolute terms: presence 1, x = distance travelled / road length,
y = lateral position / road width between lane centres (0 = centre of the rightmost lane,
1 = centre of the leftmost), vx = speed / v_max, vy = lateral speed / v_max.
Rows 1..N are the N surrounding vehicles nearest to the ego by longitudinal distance (nearest
first; ties by id), within ``perception_m``, relative to the ego: x = dx / x_scale, y = dy / road
width, vx = dvx / v_scale, vy = dvy / v_scale, each clipped to [-1, 1]. Absent rows are all zero.
With ``absolute_differences`` the relative x and vx are the paper's |dx| and |dv| (eq. 25-26).
"""

from __future__ import annotations

import numpy as np
from gymnasium import spaces

from highway_sumo.config import EnvConfig
from highway_sumo.sim.simulation import VehicleTable


class Observer:
    def __init__(self, config: EnvConfig):
        self.config = config
        obs = config.observation
        self.features = obs.features
        self.shape = (obs.vehicles + 1, len(obs.features))
        road = config.road
        self.width = max(road.lane_width_m * (road.lanes - 1), road.lane_width_m)
        self.space = spaces.Box(low=-1.0, high=1.0, shape=self.shape, dtype=np.float32)

    def observe(self, table: VehicleTable, ego_start: float) -> np.ndarray:
        cfg, obs = self.config, self.config.observation
        out = np.zeros(self.shape, dtype=np.float32)
        v_max = cfg.ego.max_speed_mps
        ego = {
            "presence": 1.0,
            "x": (table.x[0] - ego_start) / cfg.road.length_m,
            "y": table.lateral[0] / self.width,
            "vx": table.vx[0] / v_max,
            "vy": table.vy[0] / v_max,
        }
        out[0] = [ego[f] for f in self.features]
        dx = table.x[1:] - table.x[0]
        seen = np.flatnonzero(np.abs(dx) <= obs.perception_m)
        ids = table.ids[1:]
        order = sorted(seen, key=lambda i: (abs(dx[i]), ids[i]))[: obs.vehicles]
        if not order:
            return out
        idx = np.asarray(order) + 1
        rel = {
            "presence": np.ones(len(idx)),
            "x": (table.x[idx] - table.x[0]) / obs.x_scale_m,
            "y": (table.lateral[idx] - table.lateral[0]) / self.width,
            "vx": (table.vx[idx] - table.vx[0]) / obs.v_scale_mps,
            "vy": (table.vy[idx] - table.vy[0]) / obs.v_scale_mps,
        }
        if obs.absolute_differences:
            rel["x"], rel["vx"] = np.abs(rel["x"]), np.abs(rel["vx"])
        rows = np.stack([rel[f] for f in self.features], axis=1)
        out[1 : 1 + len(idx)] = np.clip(rows, -1.0, 1.0)
        return out
