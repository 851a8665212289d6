"""``render_mode="rgb_array"``: a top-down frame of the road around the ego, drawn with numpy.

The frame follows the ego (it sits at ``EGO_AT`` of the width, the road ahead to its right), the
leftmost lane on top as seen in the driving direction (left to right); the ego is orange, the
other cars green, at their true length and width. A lane that exists on part of the road only (a
merge's acceleration lane, an exit's deceleration lane, a lane that drops) is a lighter grey.
Drawing is numpy array slicing, no plotting library: about 5 ms a frame on this project's 2-core
machine, so recording costs about as much as a few policy steps.
"""

from __future__ import annotations

import numpy as np

from highway_sumo.config import EnvConfig
from highway_sumo.sim.road.frame import StraightRoad, lanes_present
from highway_sumo.sim.vehicle_table import VehicleTable

WIDTH_PX, HEIGHT_PX = 600, 150  # highway-env's default screen
PX_PER_M = 5.0
EGO_AT = 0.3
GRASS, ROAD, MARKING = (70, 110, 60), (100, 100, 100), (230, 230, 230)
PART_ROAD = (135, 135, 135)  # a lane on part of the road only: it begins or ends
CAR, EGO = (50, 200, 80), (255, 128, 0)


class FrameRenderer:
    def __init__(self, config: EnvConfig, road=None):
        """``road``: the simulation's road frame (sim/road/frame.py; default the straight road's): a lane is
        drawn where it exists, so a ramp's lane appears beside the road and an ending lane ends."""
        self.road = road or StraightRoad(config)
        self.lanes, self.lane_width = self.road.lanes, config.road.lane_width_m
        self.length, self.width = config.vehicle.length_m, config.vehicle.width_m
        self.lane_px = self.lane_width * PX_PER_M
        self.road_px = int(round(self.lanes * self.lane_px))
        self.top = (HEIGHT_PX - self.road_px) // 2
        # each lane's spans (one per edge on a network) joined into stretches, and the road's extent
        self.stretches = {lane: _joined(spans) for lane, spans in self.road.lane_spans.items()}
        ends = [end for spans in self.stretches.values() for span in spans for end in span]
        self.extent = (min(ends), max(ends)) if ends else (0.0, 0.0)

    def _row(self, lateral_m: float) -> float:
        """Pixel row of a lateral position (metres from the centre of lane 0, positive to the left)."""
        from_left_edge = (self.lanes - 0.5) * self.lane_width - lateral_m
        return self.top + from_left_edge * PX_PER_M

    def _part_of_road(self, lane: int, columns: np.ndarray) -> np.ndarray:
        """The columns where road lane ``lane`` lies on a stretch shorter than the road: it begins or ends."""
        part = np.zeros(len(columns), dtype=bool)
        for low, high in self.stretches.get(lane, []):
            if low > self.extent[0] + 1.0 or high < self.extent[1] - 1.0:
                part |= (columns + 1 / PX_PER_M > low) & (columns < high)
        return part

    def frame(self, table: VehicleTable) -> np.ndarray:
        img = np.empty((HEIGHT_PX, WIDTH_PX, 3), dtype=np.uint8)
        img[:] = GRASS
        origin = float(table.x[0]) - EGO_AT * WIDTH_PX / PX_PER_M  # road position at column 0
        columns = np.arange(WIDTH_PX) / PX_PER_M + origin  # each column's road position
        # present[k]: the columns where road lane k exists (row k counted from the top: the leftmost lane)
        present = [lanes_present(self.road, self.lanes - 1 - k, columns, columns + 1 / PX_PER_M)
                   for k in range(self.lanes)]
        for k in range(self.lanes):
            top = self.top + int(round(k * self.lane_px))
            rows = slice(top, self.top + int(round((k + 1) * self.lane_px)))
            img[rows, present[k]] = ROAD
            img[rows, present[k] & self._part_of_road(self.lanes - 1 - k, columns)] = PART_ROAD
        dash = columns % 12.0 < 6.0  # 6 m dashes every 12 m
        none = np.zeros(WIDTH_PX, dtype=bool)
        for k in range(self.lanes + 1):  # dashed between two lanes, solid at the road's edge
            row = min(self.top + int(round(k * self.lane_px)), HEIGHT_PX - 1)
            above, below = (present[k - 1] if k > 0 else none), (present[k] if k < self.lanes else none)
            img[row, (above & below & dash) | (above ^ below)] = MARKING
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


def _joined(spans: list[tuple[float, float]]) -> list[tuple[float, float]]:
    """Spans that touch (an edge ending where the next begins) joined into one."""
    out: list[list[float]] = []
    for low, high in sorted(spans):
        if out and low <= out[-1][1] + 1e-6:
            out[-1][1] = max(out[-1][1], high)
        else:
            out.append([low, high])
    return [(low, high) for low, high in out]
