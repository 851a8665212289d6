"""The road of a SUMO network in the road's own coordinates (see sim/road/frame.py).

A network's edges carry their own lane numbers and lane positions; the agent, MOBIL and the
observation need one road. The ego's route defines it: a *position* is the distance along the
route (the edges' lengths added up, internal junction lanes included), and *road lanes* are lined
up across edges through the lane connections, counted from the rightmost lane anywhere. On an
on-ramp merge the acceleration lane is road lane 0 and the main road's lanes are 1..3 on every
edge, although SUMO numbers them 0..2 before the merge and 1..3 beside it. Edges off the route
(the ramp that joins it, the road an exit leaves) are placed the same way, from the connections
that join them to it; a vehicle on a lane that no connection reaches is not on the road (the
observation and MOBIL do not see it).

Where a lane stops leading along the ego's route, SUMO's own route planning says so
(``vehicle.getBestLanes``): how far the lane goes, and how many lane changes, and which way, reach
one that goes on. That is what strands the ego at the end of a merge, lane drop or missed exit,
and what the reference driver's strategic lane changes follow.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass
from pathlib import Path

import sumolib

from highway_sumo.config import EnvConfig
from highway_sumo.errors import ConfigError, SumoError
from highway_sumo.sim.road.frame import VehicleReads
from highway_sumo.sim.road.kind import RoadKind
from highway_sumo.sim.scene import take_ego_control
from highway_sumo.sim.session import FastCalls
from highway_sumo.sim.sumo_files import EGO_ID, EGO_ROUTE_ID, EGO_TYPE
from highway_sumo.sim.traffic_plan import EgoStart

ENTRY_WAIT_S = 5.0  # how long the ego may wait for SUMO to find it room at its start
MAX_PLACED_M = 3000.0  # edges farther than this before or beyond the route are not on the road


@dataclass(frozen=True)
class RoadLane:
    road_lane: int  # its lane across the road, 0 = the rightmost anywhere
    offset: float  # the road position of its start
    lowest: int  # the road lanes of its edge: lowest..highest
    highest: int


MIN_ROUTE_M = 100.0  # a route shorter than this cannot hold an episode


class NetworkKind(RoadKind):
    """A road kind whose road is a SUMO network's along the ego's route (the built-in networks subclass it)."""

    def make_road(self, config: EnvConfig, net_file: Path) -> NetworkRoad:
        return NetworkRoad(net_file, self.ego_route, self.road.lane_width_m, self.road.destination_m)


class FileNetwork(NetworkKind):
    """``road.network: file``: a SUMO network of the user's (``road.net_file``), driven along ``road.ego_route``
    (sim/sumo_files.py reads the file; there are no sources to build)."""

    network = "file"


class NetworkRoad:
    """A SUMO network's road along the ego's route (a sim/road/frame.py ``Road``)."""

    def __init__(self, net_file: Path, ego_route: tuple[str, ...], lane_width: float | None = None,
                 destination_m: float | None = None):
        """``lane_width``: what lateral positions count a lane as (None: the width of the route's first lane)."""
        self.net_file = Path(net_file)
        try:
            net = sumolib.net.readNet(str(net_file), withInternal=True)
        except Exception as err:  # sumolib raises whatever its XML parser raised
            raise ConfigError(f"road.net_file {net_file}: SUMO's network could not be read ({err})") from None
        self.route = tuple(ego_route)
        self._check_route(net)
        self.lane_width = lane_width or net.getEdge(self.route[0]).getLane(0).getWidth()
        shift, offset = self._place_edges(net)
        low = min(shift.values())
        self.lanes_by_id: dict[str, RoadLane] = {}
        for eid, s in shift.items():
            edge = net.getEdge(eid)
            lowest, highest = s - low, s - low + edge.getLaneNumber() - 1
            for lane in edge.getLanes():
                self.lanes_by_id[lane.getID()] = RoadLane(lowest + lane.getIndex(), offset[eid], lowest, highest)
        self._place_internal_lanes(net, offset)
        self.lanes = max(r.highest for r in self.lanes_by_id.values()) + 1
        self.lane_spans: dict[int, list[tuple[float, float]]] = {}
        for eid in shift:
            for lane in net.getEdge(eid).getLanes():
                where = self.lanes_by_id[lane.getID()]
                self.lane_spans.setdefault(where.road_lane, []).append((where.offset, where.offset + lane.getLength()))
        self.length = sum(net.getEdge(e).getLength() for e in self.route) + sum(
            self._via_length(net, a, b) for a, b in zip(self.route, self.route[1:]))
        if self.length < MIN_ROUTE_M:
            raise ConfigError(f"road.ego_route: the ego's route through {self.net_file} is {self.length:.0f} m long, "
                              f"too short for an episode (at least {MIN_ROUTE_M:g} m)")
        if destination_m is not None and destination_m > self.length:
            raise ConfigError(f"road.destination_m {destination_m:g} lies beyond the end of the ego's route "
                              f"({self.length:.0f} m along road.ego_route): the ego would leave the network first")
        self.destination = destination_m if destination_m is not None else self.length - 50.0
        self._route_end_offset = {e: self.length - offset[e] for e in self.route}
        first = net.getEdge(self.route[0])
        self.first_edge_lanes = first.getLaneNumber()
        self.first_edge_length = first.getLength()
        self._calls = FastCalls()
        self._ego_edge = ""  # the edge the ego was on at the last entered_edge

    # ----------------------------------------------------------------------------- the map
    def _check_route(self, net) -> None:
        for eid in self.route:
            if not net.hasEdge(eid):
                raise ConfigError(f"road.ego_route: the edge {eid!r} is not in {self.net_file}")
        for a, b in zip(self.route, self.route[1:]):
            if net.getEdge(b) not in net.getEdge(a).getOutgoing():
                raise ConfigError(f"road.ego_route: no lane of edge {a!r} leads to {b!r} in {self.net_file}")

    @staticmethod
    def _via_length(net, a: str, b: str) -> float:
        """The length of the internal junction lane from edge ``a`` onto ``b`` (0 without internal links)."""
        for conn in net.getEdge(a).getOutgoing()[net.getEdge(b)]:
            via = conn.getViaLaneID()
            if via:
                return net.getLane(via).getLength()
        return 0.0

    def _place_edges(self, net) -> tuple[dict[str, int], dict[str, float]]:
        """Each reachable edge's lane shift (road lane = shift + its lane index, before normalising) and
        the road position of its start: the route first, then outward through the connections."""
        shift: dict[str, int] = {self.route[0]: 0}
        offset: dict[str, float] = {self.route[0]: 0.0}
        for a, b in zip(self.route, self.route[1:]):
            conn = net.getEdge(a).getOutgoing()[net.getEdge(b)][0]
            shift[b] = shift[a] + conn.getFromLane().getIndex() - conn.getToLane().getIndex()
            offset[b] = offset[a] + net.getEdge(a).getLength() + self._via_length(net, a, b)
        route_end = offset[self.route[-1]] + net.getEdge(self.route[-1]).getLength()
        queue = deque(self.route)
        while queue:
            eid = queue.popleft()
            edge = net.getEdge(eid)
            neighbours = [(t, conns[0], offset[eid] + edge.getLength() + self._via_length(net, eid, t.getID()))
                          for t, conns in edge.getOutgoing().items()]  # edges it leads onto
            neighbours += [(src, src.getOutgoing()[edge][0],
                            offset[eid] - self._via_length(net, src.getID(), eid) - src.getLength())
                           for src in edge.getIncoming()]  # edges that lead onto it
            for other, conn, start in neighbours:
                oid = other.getID()
                if oid in shift or oid.startswith(":") or not -MAX_PLACED_M <= start <= route_end + MAX_PLACED_M:
                    continue
                # the connection joins a lane of each: their road lanes are the same
                mine, theirs = ((conn.getFromLane(), conn.getToLane()) if conn.getFrom() == edge
                                else (conn.getToLane(), conn.getFromLane()))
                shift[oid] = shift[eid] + mine.getIndex() - theirs.getIndex()
                offset[oid] = start
                queue.append(oid)
        return shift, offset

    def _place_internal_lanes(self, net, offset: dict[str, float]) -> None:
        """An internal junction lane continues the lane it comes from (``offset``: each placed edge's start)."""
        for eid in offset:
            edge = net.getEdge(eid)
            for conns in edge.getOutgoing().values():
                for c in conns:
                    via = c.getViaLaneID()
                    if via and via not in self.lanes_by_id:
                        start = self.lanes_by_id[c.getFromLane().getID()]
                        self.lanes_by_id[via] = RoadLane(start.road_lane, offset[eid] + edge.getLength(),
                                                         start.road_lane, start.road_lane)

    # ----------------------------------------------------------------------------- reads
    def _where(self, v, vid: str) -> RoadLane | None:
        return self.lanes_by_id.get(v.getLaneID(vid))

    def read(self, v) -> VehicleReads:
        """Every vehicle on the road: its road lane, road position and speed."""
        id_list, lane_id, position, speed = self._calls(v, "getIDList", "getLaneID", "getLanePosition", "getSpeed")
        out = VehicleReads([], [], [], [])
        for vid in id_list():
            where = self.lanes_by_id.get(lane_id(vid))
            if where is not None:
                out.ids.append(vid)
                out.lane.append(where.road_lane)
                out.position.append(where.offset + position(vid))
                out.speed.append(speed(vid))
        return out

    def desired_speeds(self, v, ids: list[str], desired_speed: dict[str, float]) -> list[float]:
        """A car's desired speed is SUMO's (its speed factor times the lane's limit), the ego's
        ``desired_speed``'s."""
        return [desired_speed[i] if i in desired_speed else v.getAllowedSpeed(i) for i in ids]

    def lateral(self, v, reads: VehicleReads) -> list[float]:
        """Each vehicle's lateral position from the centre of road lane 0, positive to the left."""
        return [lane * self.lane_width + v.getLateralLanePosition(vid) for vid, lane in zip(reads.ids, reads.lane)]

    def lane(self, v, vid: str) -> int:
        return self._where(v, vid).road_lane

    def position(self, v, vid: str) -> float:
        return self._where(v, vid).offset + v.getLanePosition(vid)

    def lane_from_right(self, v, vid: str) -> int:
        """The lane counted from the rightmost lane of its edge that leads on along its route (-1: in an
        acceleration lane right of it); an edge whose every lane ends counts from its rightmost."""
        where = self._where(v, vid)
        through = [k for k, (end, _) in self.lane_ends(v, vid).items() if end == math.inf]
        return where.road_lane - (min(through) if through else where.lowest)

    def lane_bounds(self, v, vid: str) -> tuple[int, int]:
        where = self._where(v, vid)
        return where.lowest, where.highest

    def change_lane(self, v, vid: str, road_lane: int, duration_s: float) -> None:
        """SUMO's lane change to ``road_lane``, in the numbering of the edge ``vid`` is on now."""
        where = self._where(v, vid)
        v.changeLane(vid, min(max(road_lane, where.lowest), where.highest) - where.lowest, duration_s)

    def lane_end_ahead(self, v, vid: str) -> float:
        """How far ahead ``vid``'s lane stops leading along its route (inf: it leads to the route's end)."""
        return self.lane_ends(v, vid).get(self.lane(v, vid), (math.inf, 0))[0]

    def start_episode(self) -> None:
        self._ego_edge = ""

    def enter(self, sim, ego: EgoStart) -> EgoStart:
        """The ego enters at the start of its route, once the flows have warmed up, where no car is nearer than
        ego.start_clearance_m in its lane (``ego``: its drawn speed; the lane and position are the config's)."""
        cfg, v = sim.config, sim.traci.vehicle
        first, lanes = self.route[0], self.first_edge_lanes
        lane = cfg.ego.start_lane if cfg.ego.start_lane is not None else lanes // 2
        if lane >= lanes:
            raise ConfigError(f"ego.start_lane {lane} does not exist on edge {first!r}, the first of the ego's "
                              f"route ({lanes} lane{'s' if lanes > 1 else ''})")
        front = cfg.ego.start_position_m + cfg.vehicle.length_m
        if front > self.first_edge_length:
            raise ConfigError(f"ego.start_position_m {cfg.ego.start_position_m:g} puts the ego beyond edge {first!r}, "
                              f"the first of its route ({self.first_edge_length:.0f} m long)")
        # It enters at its drawn speed, or slower where the traffic there is slower (SUMO's highest safe
        # speed: "max", under a top speed lowered to the draw until it is in).
        v.add(EGO_ID, EGO_ROUTE_ID, typeID=EGO_TYPE, departLane=str(lane), departPos=f"{front:.6f}", departSpeed="max")
        v.setMaxSpeed(EGO_ID, ego.speed)
        sim.desired_speed[EGO_ID] = cfg.ego.max_speed_mps
        # SUMO lets it in where its checks pass; the cars taken off are gone from the next step on, and the
        # flows go on entering behind it meanwhile.
        start_lane, clearance = f"{first}_{lane}", cfg.ego.start_clearance_m
        for _ in range(round(ENTRY_WAIT_S / cfg.simulation.step_s)):
            for vid in v.getIDList():
                if v.getLaneID(vid) == start_lane and abs(v.getLanePosition(vid) - front) < clearance:
                    v.remove(vid)
            sim.traci.simulationStep()
            if EGO_ID in v.getIDList():
                break
        else:
            raise SumoError(f"SUMO did not let the ego enter edge {first!r} lane {lane} at {front:g} m within "
                            f"{ENTRY_WAIT_S:g} s (no safe gap); raise ego.start_clearance_m")
        v.setMaxSpeed(EGO_ID, cfg.ego.max_speed_mps)
        speed = v.getSpeed(EGO_ID)
        take_ego_control(sim)
        position = self.position(v, EGO_ID)
        self.entered_edge(v, EGO_ID)  # the edge it entered on
        return EgoStart(self.lane(v, EGO_ID), position, speed)

    def entered_edge(self, v, vid: str) -> bool:
        edge = v.getRoadID(vid)
        if edge == self._ego_edge or edge.startswith(":"):
            return False  # the same edge, or a junction's internal lane between two
        self._ego_edge = edge
        return True

    def lane_ends(self, v, vid: str) -> dict[int, tuple[float, int]]:
        """For each road lane of ``vid``'s edge: how far ahead it stops leading along ``vid``'s route
        (inf: it reaches the route's end), and the lane changes from it to the nearest lane that leads
        on (negative: to the right). Empty on an internal junction lane."""
        edge_id = v.getRoadID(vid)
        to_route_end = self._route_end_offset.get(edge_id)
        position = v.getLanePosition(vid)
        out = {}
        for lane_id, length, _, offset, *_ in v.getBestLanes(vid):
            lane = self.lanes_by_id.get(lane_id)
            if lane is None:
                continue
            # SUMO measures from the start of the edge; reaching the route's end is no lane end
            reaches_end = to_route_end is not None and length >= to_route_end - 1e-6
            out[lane.road_lane] = (math.inf, 0) if reaches_end else (length - position, int(offset))
        return out
