"""The road's own coordinates: where each vehicle is along the road and in which of its lanes.

Everything above SUMO (snapshots for MOBIL, the observation, the reward, the ego's lane targets)
works in these coordinates: a *position* is the front bumper's distance along the road and a
*road lane* counts the road's lanes from the rightmost. :class:`Road` is what every road offers, so
that no caller asks which road it has. :class:`StraightRoad` is the one-edge highway, where both are
SUMO's own lane position and lane index, and no lane ever ends. The road of a network
(sim/road/network.py) maps every lane of the net onto them. :class:`StraightNetwork` is the road kind
``road.network: straight`` (sim/road/kind.py): the one edge ``highway``, ``road.length_m`` long.
"""

from __future__ import annotations

import math
from typing import NamedTuple, Protocol

import numpy as np

from highway_sumo.config import EnvConfig
from highway_sumo.sim.road import net_xml
from highway_sumo.sim.road.kind import RoadKind
from highway_sumo.sim.scene import place_ego
from highway_sumo.sim.session import FastCalls
from highway_sumo.sim.sumo_files import EDGE_ID, ROUTE_ID
from highway_sumo.sim.traffic_plan import EgoStart


class VehicleReads(NamedTuple):
    """Every vehicle on the road at one instant, in SUMO's order (``vehicle.getIDList``): what the traffic
    snapshots and the vehicle table of that instant are built from, read from SUMO once."""

    ids: list[str]
    lane: list[int]  # road lanes
    position: list[float]  # road positions of the front bumpers
    speed: list[float]


class Road(Protocol):
    """A road in its own coordinates (``v``: libsumo's or TraCI's vehicle domain)."""

    lanes: int  # road lanes in all
    length: float  # along the ego's route
    destination: float  # the road position where the ego arrives
    lane_width: float
    lane_spans: dict[int, list[tuple[float, float]]]  # road lane -> the stretches of road position it covers

    def read(self, v) -> VehicleReads: ...
    def desired_speeds(self, v, ids: list[str], desired_speed: dict[str, float]) -> list[float]: ...
    def lateral(self, v, reads: VehicleReads) -> list[float]: ...
    def lane(self, v, vid: str) -> int: ...
    def position(self, v, vid: str) -> float: ...
    def lane_from_right(self, v, vid: str) -> int: ...
    def lane_bounds(self, v, vid: str) -> tuple[int, int]: ...
    def change_lane(self, v, vid: str, road_lane: int, duration_s: float) -> None: ...

    def lane_end_ahead(self, v, vid: str) -> float:
        """How far ahead ``vid``'s lane stops leading along its route (inf: it does not)."""

    def lane_ends(self, v, vid: str) -> dict[int, tuple[float, int]]:
        """For each road lane beside ``vid``: how far ahead it stops leading along the route (inf: it does not),
        and the lane changes from it to the nearest lane that leads on."""

    def start_episode(self) -> None:
        """Forget the episode before (the edge the ego was on)."""

    def enter(self, sim, ego: EgoStart) -> EgoStart:
        """The ego's entry, once the traffic source has entered (sim/scene.py); returns where it is on the road."""

    def entered_edge(self, v, vid: str) -> bool:
        """Whether ``vid`` is on another edge than at the last call: a lane change under way is then said
        again in the new edge's lane numbering."""


class StraightRoad:
    """One straight edge: position = SUMO's lane position, road lane = SUMO's lane index."""

    def __init__(self, config: EnvConfig):
        self.lanes = config.road.lanes
        self.length = config.road.length_m
        self.destination = config.road.destination
        self.lane_width = config.road.lane_width_m
        self._lane0_y = -(self.lanes - 0.5) * self.lane_width  # netconvert's lane-0 centre
        # road lane -> the stretches of road position where it exists (what the grid's on_road layer and
        # the rendered frame show)
        self.lane_spans = {k: [(0.0, self.length)] for k in range(self.lanes)}
        self._through = {k: (math.inf, 0) for k in range(self.lanes)}  # every lane leads to the road's end
        self._calls = FastCalls()

    def depart(self, position: float) -> tuple[str, float]:
        """The route and the lane position where a car placed at road ``position`` starts (the ring's
        depends on where it lies)."""
        return ROUTE_ID, position

    def read(self, v) -> VehicleReads:
        """Every vehicle's road lane, position and speed (``v``: libsumo's or TraCI's vehicle domain)."""
        id_list, lane, position, speed = self._calls(v, "getIDList", "getLaneIndex", "getLanePosition", "getSpeed")
        ids = list(id_list())
        return VehicleReads(ids, [lane(i) for i in ids], [position(i) for i in ids], [speed(i) for i in ids])

    def desired_speeds(self, v, ids: list[str], desired_speed: dict[str, float]) -> list[float]:
        """The desired speeds of ``ids`` (``desired_speed``: the ones the simulation set)."""
        return [desired_speed[i] for i in ids]

    def lateral(self, v, reads: VehicleReads) -> list[float]:
        """Each vehicle's lateral position from the centre of road lane 0, positive to the left."""
        (position,) = self._calls(v, "getPosition")
        return [position(i)[1] - self._lane0_y for i in reads.ids]

    def lane(self, v, vid: str) -> int:
        return v.getLaneIndex(vid)

    def position(self, v, vid: str) -> float:
        return v.getLanePosition(vid)

    def lane_from_right(self, v, vid: str) -> int:
        """The lane counted from the rightmost lane of the vehicle's edge that leads on along its route
        (what the reward's lane term reads): here SUMO's lane index."""
        return v.getLaneIndex(vid)

    def lane_bounds(self, v, vid: str) -> tuple[int, int]:
        """The lowest and highest road lane where ``vid`` is now."""
        return 0, self.lanes - 1

    def change_lane(self, v, vid: str, road_lane: int, duration_s: float) -> None:
        v.changeLane(vid, road_lane, duration_s)

    def lane_end_ahead(self, v, vid: str) -> float:
        """How far ahead ``vid``'s lane stops leading along its route (inf: it does not)."""
        return math.inf

    def lane_ends(self, v, vid: str) -> dict[int, tuple[float, int]]:
        return dict(self._through)

    def start_episode(self) -> None:
        pass

    def enter(self, sim, ego: EgoStart) -> EgoStart:
        return place_ego(sim, ego)  # beside the placed cars, all inserted at t = 0

    def entered_edge(self, v, vid: str) -> bool:
        return False  # one edge


class StraightNetwork(RoadKind):
    network = "straight"
    # The straight road's cars are placed apart already (sim/scene.py): SUMO inserts them where they are told.
    insertion_args = ("--insertion-checks", "none")

    def sources(self, basename: str) -> dict[str, str]:
        road = self.road
        nodes = (
            "<nodes>\n"
            '    <node id="start" x="0.00" y="0.00"/>\n'
            f'    <node id="end" x="{road.length_m:.2f}" y="0.00"/>\n'
            "</nodes>\n"
        )
        edges = (
            "<edges>\n"
            f'    <edge id="{EDGE_ID}" from="start" to="end" numLanes="{road.lanes}" '
            f'speed="{road.speed_limit_mps:.2f}" width="{road.lane_width_m:.2f}"/>\n'
            "</edges>\n"
        )
        return {f"{basename}.nod.xml": nodes, f"{basename}.edg.xml": edges,
                f"{basename}.netccfg": net_xml.netconvert_config(basename)}

    def route_rows(self, config: EnvConfig) -> str:
        # every car drives the one edge; each gets its own desired speed at reset (vehicle.setMaxSpeed)
        return f'    <route id="{ROUTE_ID}" edges="{EDGE_ID}"/>\n'

    def make_road(self, config: EnvConfig, net_file):
        return StraightRoad(config)


def lanes_present(road, lane: int, starts: np.ndarray, ends: np.ndarray) -> np.ndarray:
    """For each stretch ``starts[i]..ends[i]`` of road position, whether road lane ``lane`` exists on any of it."""
    present = np.zeros(len(starts), dtype=bool)
    for low, high in road.lane_spans.get(lane, []):
        present |= (ends > low) & (starts < high)
    return present
