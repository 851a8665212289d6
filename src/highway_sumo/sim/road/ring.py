"""The ring road's coordinates (``road.network: ring``): one lane, closed on itself.

A car's *ring position* is its distance round the ring from the start of edge ``bottom``, in
[0, length). The road position the simulation works in is centred on the ego: the ego's grows without
end (its distance driven since it entered, from where it entered), and every other car sits within half
a ring of it, ahead or behind, where it is nearer. So the leader and the follower the snapshots, the
observation and the ego's drivers find are the cars just ahead and just behind on the ring, and
distances never jump when someone passes the end of an edge.

:class:`RingNetwork` is the road kind (sim/road/kind.py): Flow's and Sugiyama's ring road, no main road but
a closed one-lane ring ``road.length_m`` around: four quarter arcs ``bottom``, ``right``, ``top``, ``left``
(Flow's names), each told its length, so that the four add up to the ring's exactly. Every car starts on
one of four routes, one lap from each quarter, repeated as many times as the longest episode could need.
"""

from __future__ import annotations

import math

from highway_sumo.config import EnvConfig
from highway_sumo.sim.road import net_xml
from highway_sumo.sim.road.kind import RoadKind
from highway_sumo.sim.road.frame import VehicleReads
from highway_sumo.sim.scene import place_ego
from highway_sumo.sim.session import FastCalls
from highway_sumo.sim.sumo_files import EGO_ID
from highway_sumo.sim.traffic_plan import EgoStart

RING_EDGES = ("bottom", "right", "top", "left")  # counter-clockwise from the bottom, each a quarter of the ring
RING_ARC_POINTS = 12  # shape points per quarter arc (the drawing only: each edge is told its length)


def centred(ring_position, origin: float, at: float, length: float):
    """Where ``ring_position`` lies for a car at ring position ``origin`` whose road position is ``at``: ``at``
    plus the offset round the ring to it, within half a ring ahead or behind (arrays too)."""
    half = length / 2
    return at + (ring_position - origin + half) % length - half


def ring_routes() -> dict[str, tuple[str, ...]]:
    """The ring's routes, one lap from each quarter (``ring_bottom``, ...), by id; SUMO repeats them."""
    return {f"ring_{name}": tuple(RING_EDGES[(k + j) % 4] for j in range(4)) for k, name in enumerate(RING_EDGES)}


class RingNetwork(RoadKind):
    network = "ring"

    def sources(self, basename: str) -> dict[str, str]:
        """The ring's four nodes on a circle of circumference ``road.length_m`` and its four quarter arcs."""
        road = self.road
        radius, quarter = road.length_m / (2 * math.pi), road.length_m / 4
        angles = [-math.pi / 2 + k * math.pi / 2 for k in range(5)]  # bottom, right, top, left, bottom again
        nodes = [(f"n_{name}", radius * math.cos(a), radius * math.sin(a)) for name, a in zip(RING_EDGES, angles)]
        edges = ""
        for k, name in enumerate(RING_EDGES):
            start, end = angles[k], angles[k + 1]
            shape = " ".join(f"{radius * math.cos(start + (end - start) * j / RING_ARC_POINTS):.3f},"
                             f"{radius * math.sin(start + (end - start) * j / RING_ARC_POINTS):.3f}"
                             for j in range(RING_ARC_POINTS + 1))
            edges += net_xml.edge(name, nodes[k][0], nodes[(k + 1) % 4][0], 1, road, shape).replace(
                "/>", f' length="{quarter:.4f}"/>')
        node_rows = "".join(f'    <node id="{i}" x="{x:.3f}" y="{y:.3f}"/>\n' for i, x, y in nodes)
        return {
            f"{basename}.nod.xml": f"<nodes>\n{node_rows}</nodes>\n",
            f"{basename}.edg.xml": f"<edges>\n{edges}</edges>\n",
            f"{basename}.netccfg": net_xml.netconvert_config(basename, (), ("no-internal-links",
                                                                            "offset.disable-normalization")),
        }

    def route_rows(self, config: EnvConfig) -> str:
        # A car's route goes round as many times as the longest episode could need (from its quarter of the ring).
        laps = math.ceil((config.traffic.warmup_s + config.simulation.episode_s) * config.road.speed_limit_mps
                         / config.road.length_m) + 1
        return "".join(f'    <route id="{rid}" edges="{" ".join(edges)}" repeat="{laps}"/>\n'
                       for rid, edges in ring_routes().items())

    def make_road(self, config: EnvConfig, net_file):
        return RingRoad(config)


class RingRoad:
    def __init__(self, config: EnvConfig):
        self.lanes = 1
        self.length = config.road.length_m
        self.destination = math.inf
        self.lane_width = config.road.lane_width_m
        self.lane_spans = {0: [(-math.inf, math.inf)]}
        self._quarter = self.length / len(RING_EDGES)
        self._offsets = {edge: k * self._quarter for k, edge in enumerate(RING_EDGES)}
        self._calls = FastCalls()
        self._ego_origin: float | None = None

    def depart(self, ring_position: float) -> tuple[str, float]:
        """The route (starting on the quarter where ``ring_position`` lies) and the lane position on its first
        edge where a car starts."""
        ring_position %= self.length
        k = min(int(ring_position // self._quarter), len(RING_EDGES) - 1)
        return f"ring_{RING_EDGES[k]}", ring_position - k * self._quarter

    def ring_position(self, v, vid: str) -> float:
        return self._offsets[v.getRoadID(vid)] + v.getLanePosition(vid)

    def _ego_position(self, v, ego_ring: float) -> float:
        distance = v.getDistance(EGO_ID)
        if self._ego_origin is None:  # its first reading of the episode: where it entered
            self._ego_origin = ego_ring - distance
        return self._ego_origin + distance

    def read(self, v) -> VehicleReads:
        id_list, road_id, lane_position, speed = self._calls(v, "getIDList", "getRoadID", "getLanePosition",
                                                             "getSpeed")
        ids = list(id_list())
        offsets = self._offsets
        ring = [offsets[road_id(i)] + lane_position(i) for i in ids]
        if EGO_ID in ids:
            ego_ring = ring[ids.index(EGO_ID)]
            ego_position = self._ego_position(v, ego_ring)
            position = [centred(r, ego_ring, ego_position, self.length) for r in ring]
        else:
            position = ring
        return VehicleReads(ids, [0] * len(ids), position, [speed(i) for i in ids])

    def desired_speeds(self, v, ids: list[str], desired_speed: dict[str, float]) -> list[float]:
        return [desired_speed[i] for i in ids]

    def lateral(self, v, reads: VehicleReads) -> list[float]:
        """Each car's offset from the lane's centre, positive to the left (all in lane 0)."""
        (lateral,) = self._calls(v, "getLateralLanePosition")
        return [lateral(i) for i in reads.ids]

    def lane(self, v, vid: str) -> int:
        return 0

    def position(self, v, vid: str) -> float:
        ego_ring = self.ring_position(v, EGO_ID)
        ego_position = self._ego_position(v, ego_ring)
        if vid == EGO_ID:
            return ego_position
        return centred(self.ring_position(v, vid), ego_ring, ego_position, self.length)

    def lane_from_right(self, v, vid: str) -> int:
        return 0

    def lane_bounds(self, v, vid: str) -> tuple[int, int]:
        return 0, 0

    def change_lane(self, v, vid: str, road_lane: int, duration_s: float) -> None:
        raise ValueError(f"the ring has one lane: {vid} cannot change to lane {road_lane}")

    def lane_end_ahead(self, v, vid: str) -> float:
        return math.inf

    def lane_ends(self, v, vid: str) -> dict[int, tuple[float, int]]:
        return {0: (math.inf, 0)}

    def start_episode(self) -> None:
        self._ego_origin = None

    def enter(self, sim, ego: EgoStart) -> EgoStart:
        return place_ego(sim, ego)  # beside the placed cars, all inserted at t = 0

    def entered_edge(self, v, vid: str) -> bool:
        return False  # no lane change to say again: the ring has one lane
