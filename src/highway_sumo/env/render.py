"""``render_mode="rgb_array"``: a top-down frame of the road around the ego, drawn with numpy.

The frame follows the ego (it sits at ``EGO_AT`` of the width, the road ahead to its right), the
leftmost lane on top as seen in the driving direction; the ego is orange, the other cars green,
at their true length and width. Drawing is numpy array slicing, no plotting library: about 5 ms
a frame on this project's 2-core machine, so recording costs about as much as a few policy steps.
"""

from __future__ import annotations

import numpy as np

from highway_sumo.config import EnvConfig
from highway_sumo.sim.simulation import VehicleTable

WIDTH_PX, HEIGHT_PX = 600, 150  # highway-env's default screen
PX_PER_M = 5.0
EGO_AT = 0.3
GRASS, ROAD, MARKING = (70, 110, 60), (100, 100, 100), (230, 230, 230)
CAR, EGO = (50, 200, 80), (255, 128, 0)


class FrameRenderer:
    def __init__(self, config: EnvConfig):
        road = config.road
        self.lanes, self.lane_width = road.lanes, road.lane_width_m
        self.length, self.width = config.vehicle.length_m, config.vehicle.width_m
        self.road_px = int(round(road.lanes * road.lane_width_m * PX_PER_M))
        self.top = (HEIGHT_PX - self.road_px) // 2

    def _row(self, lateral_m: float) -> float:
        """Pixel row of a lateral position (metres from the centre of lane 0, positive to the left)."""
        from_left_edge = (self.lanes - 0.5) * self.lane_width - lateral_m
        return self.top + from_left_edge * PX_PER_M

    def frame(self, table: VehicleTable) -> np.ndarray:
        img = np.empty((HEIGHT_PX, WIDTH_PX, 3), dtype=np.uint8)
        img[:] = GRASS
        img[self.top:self.top + self.road_px] = ROAD
        origin = float(table.x[0]) - EGO_AT * WIDTH_PX / PX_PER_M  # road position at column 0
        dash = (np.arange(WIDTH_PX) / PX_PER_M + origin) % 12.0 < 6.0  # 6 m dashes every 12 m
        for k in range(self.lanes + 1):
            row = min(self.top + int(round(k * self.lane_width * PX_PER_M)), HEIGHT_PX - 1)
            img[row, dash if 0 < k < self.lanes else slice(None)] = MARKING
        for i in range(len(table.ids) - 1, -1, -1):  # the ego (row 0) drawn last, on top
            front = (float(table.x[i]) - origin) * PX_PER_M
            left = int(round(front - self.length * PX_PER_M))
            right = int(round(front))
            centre = self._row(float(table.lateral[i]))
            up = int(round(centre - self.width * PX_PER_M / 2))
            down = int(round(centre + self.width * PX_PER_M / 2))
            if right < 0 or left >= WIDTH_PX:
                continue
            img[max(up, 0):max(down, 0), max(left, 0):max(right, 0)] = EGO if i == 0 else CAR
        return img
