"""The observation: ``observation.type`` kinematics (below, the default), or highway-env's
occupancy_grid and time_to_collision (env/grid_observations.py); :func:`make_observer` picks it.

Kinematics: a fixed-shape float32 array, one row per vehicle, one column per feature.

Row 0 is the ego, in absolute terms: presence 1, x = distance travelled / road length,
y = lateral position / road width between lane centres (0 = centre of the rightmost lane,
1 = centre of the leftmost), vx = speed / v_max, vy = lateral speed / v_max.
Rows 1..N are the N surrounding vehicles nearest to the ego by longitudinal distance (nearest
first; ties by id), within ``perception_m``, relative to the ego: x = dx / x_scale, y = dy / road
width, vx = dvx / v_scale, vy = dvy / v_scale, each clipped to [-1, 1]. Absent rows are all zero.
With ``layout: lanes`` rows 1..6 are instead fixed slots: the leader then the follower in the
left lane, the ego's lane and the right lane (nearest ahead / behind within ``perception_m``;
a lane off the road or an empty slot is a row of zeros).
With ``absolute_differences`` the relative x and vx are the paper's |dx| and |dv| (eq. 25-26).
The optional feature ``gap`` is the bumper-to-bumper distance along the road / ``gap_scale_m``
(negative while two vehicles overlap side by side; 0 for the ego): x at 100 m scale tells a car
alongside (|dx| < 5 m) from one 20 m away by 0.15 only. The optional feature ``closing_rate``
is 1 / time to collision along the road (the speed at which the bumper gap shrinks over the gap,
0 while it opens, 1 while the two overlap) times ``closing_rate_scale_s``, clipped to [0, 1]: for
a follower in the next lane, how hard a cut-in in front of it would be. The optional feature
``lane_end`` (for networks) is how far ahead of the ego the row's vehicle's lane goes on along the
ego's route, / ``lane_end_scale_m``, clipped to [0, 1]: the end of an acceleration lane, of a lane
that drops, of the through lanes before an exit; 1 for a lane that goes on (and on the straight road).
"""

from __future__ import annotations

import numpy as np
from gymnasium import spaces

from highway_sumo.config import EnvConfig
from highway_sumo.env.grid_observations import OccupancyGridObserver, TimeToCollisionObserver
from highway_sumo.sim.road.frame import StraightRoad
from highway_sumo.sim.vehicle_table import VehicleTable


LANE_SLOTS = 6  # leader and follower in the left, own and right lanes
# (lane offset from the ego's, ahead) -> its slot: left leader, left follower, own ..., right ...
_SLOT_OF = {(1, True): 0, (1, False): 1, (0, True): 2, (0, False): 3, (-1, True): 4, (-1, False): 5}


class Observer:
    def __init__(self, config: EnvConfig, road=None):
        """``road``: the simulation's road frame (sim/road/frame.py; default the straight road's), whose
        lanes ``y`` spans."""
        self.config = config
        obs = config.observation
        self.features = obs.features
        rows = LANE_SLOTS if obs.layout == "lanes" else obs.vehicles
        self.shape = (rows + 1, len(obs.features))
        lanes = (road or StraightRoad(config)).lanes
        self.width = max(config.road.lane_width_m * (lanes - 1), config.road.lane_width_m)
        self.space = spaces.Box(low=-1.0, high=1.0, shape=self.shape, dtype=np.float32)

    def observe(self, table: VehicleTable, ego_start: float, speed_index: int = 0) -> np.ndarray:
        """The rows of ``table`` (``speed_index``, the ego's target-speed index, is for the TTC grid)."""
        cfg, obs = self.config, self.config.observation
        out = np.zeros(self.shape, dtype=np.float32)
        v_max = cfg.ego.max_speed_mps
        ego = {
            "presence": 1.0,
            "x": self._progress(table.x[0] - ego_start),
            "y": table.lateral[0] / self.width,
            "vx": table.vx[0] / v_max,
            "vy": table.vy[0] / v_max,
            "gap": 0.0,
            "closing_rate": 0.0,
            "lane_end": self._lane_end(table, np.asarray([0]))[0] if "lane_end" in self.features else 0.0,
        }
        out[0] = [ego[f] for f in self.features]
        slots = self._lane_slots(table) if obs.layout == "lanes" else self._nearest(table)
        filled = [k for k, i in enumerate(slots) if i is not None]
        if not filled:
            return out
        idx = np.asarray([slots[k] for k in filled])
        dx = table.x[idx] - table.x[0]
        dvx = table.vx[idx] - table.vx[0]
        gaps = self._bumper_gaps(dx) if {"gap", "closing_rate"} & set(self.features) else None
        x_sign = np.abs if obs.absolute_differences else (lambda a: a)  # the paper's |dx| and |dv| (eq. 25-26)
        rel = {  # each computed only where the observation has it
            "presence": lambda: np.ones(len(idx)),
            "x": lambda: x_sign(dx / obs.x_scale_m),
            "y": lambda: (table.lateral[idx] - table.lateral[0]) / self.width,
            "vx": lambda: x_sign(dvx / obs.v_scale_mps),
            "vy": lambda: (table.vy[idx] - table.vy[0]) / obs.v_scale_mps,
            "gap": lambda: gaps / obs.gap_scale_m,
            "closing_rate": lambda: self._closing_rates(dx, gaps, dvx) * obs.closing_rate_scale_s,
            "lane_end": lambda: self._lane_end(table, idx),
        }
        rows = np.stack([rel[f]() for f in self.features], axis=1)
        out[1 + np.asarray(filled)] = np.clip(rows, -1.0, 1.0)
        return out

    def _progress(self, distance: float) -> float:
        """The ego's ``x``: its distance driven as a share of the road (on the ring, of the lap it is on)."""
        share = distance / self.config.road.length_m
        return share % 1.0 if self.config.road.network == "ring" else share

    def _lane_end(self, table: VehicleTable, rows: np.ndarray) -> np.ndarray:
        """The ``lane_end`` feature of ``rows``: how far their lanes go on ahead of the ego, scaled."""
        ahead = np.array([table.lane_end.get(int(lane), np.inf) for lane in table.lane[rows]], dtype=np.float64)
        return np.clip(ahead / self.config.observation.lane_end_scale_m, 0.0, 1.0)

    def _bumper_gaps(self, dx: np.ndarray) -> np.ndarray:
        """Bumper-to-bumper distance along the road to each vehicle (front positions ``dx`` apart),
        negative while they overlap: what a lane change into its lane must not meet."""
        return np.abs(dx) - self.config.vehicle.length_m

    @staticmethod
    def _closing_rates(dx: np.ndarray, gaps: np.ndarray, dvx: np.ndarray) -> np.ndarray:
        """1 / time to collision (s^-1): how fast each gap shrinks relative to its size; inf while the
        two overlap (the observation clips it to 1 with every feature)."""
        closing = np.where(dx >= 0, -dvx, dvx)  # a leader slower than the ego, a follower faster
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.where(gaps > 0, np.maximum(closing, 0.0) / gaps, np.inf)

    def _nearest(self, table: VehicleTable) -> list[int | None]:
        """Row indices of the N nearest vehicles by |dx| (ties by id), nearest first."""
        distance = np.abs(table.x[1:] - table.x[0])
        seen = np.flatnonzero(distance <= self.config.observation.perception_m)
        ids = table.ids[1:]
        nearest = sorted((d, ids[i], i) for d, i in zip(distance[seen].tolist(), seen.tolist()))
        return [i + 1 for _, _, i in nearest[: self.config.observation.vehicles]]

    def _lane_slots(self, table: VehicleTable) -> list[int | None]:
        """Row indices of leader and follower in the left, own and right lanes (None where empty): in each,
        the nearest by |dx| (the first row of equals), within perception_m."""
        perception, ego_x, ego_lane = self.config.observation.perception_m, table.x[0], table.lane[0]
        best: list[int | None] = [None] * LANE_SLOTS
        nearest = [np.inf] * LANE_SLOTS
        for row, (dx, offset) in enumerate(zip((table.x[1:] - ego_x).tolist(), (table.lane[1:] - ego_lane).tolist()), 1):
            slot = _SLOT_OF.get((offset, dx >= 0))
            if slot is not None and abs(dx) <= perception and abs(dx) < nearest[slot]:
                best[slot], nearest[slot] = row, abs(dx)
        return best


def make_observer(config: EnvConfig, road=None):
    """The observer of ``observation.type`` on ``road`` (the simulation's road frame): each has ``shape``,
    ``space`` and ``observe(table, ego_start, speed_index)``."""
    kinds = {"kinematics": Observer, "occupancy_grid": OccupancyGridObserver,
             "time_to_collision": TimeToCollisionObserver}
    return kinds[config.observation.type](config, road)
