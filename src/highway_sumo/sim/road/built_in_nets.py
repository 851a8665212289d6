"""The built-in road networks beyond the straight highway, as netconvert's plain-XML sources.

Each is the main road of ``road.lanes`` lanes along the x axis, ``road.length_m`` long, with one
feature at ``road.junction_at_m`` (highway-env's merge-v0 and exit-v0 are the models):

- ``merge``: an on-ramp (edge ``ramp``, one lane) joins an acceleration lane, the rightmost lane of
  edge ``merge`` (``auxiliary_lane_m`` long), which then ends; the main road is ``main_in``,
  ``merge``, ``main_out``.
- ``lane_drop``: the rightmost lane of edge ``before`` ends at the junction; ``after`` has one lane
  fewer.
- ``exit``: a deceleration lane, the rightmost lane of edge ``decel``, leads to the off-ramp
  ``exit``; the main road is ``approach``, ``decel``, ``main_out``. The ego's route takes the exit.
- ``ring``: no main road, but a closed one-lane ring ``road.length_m`` around (Flow's and Sugiyama's
  ring road): four quarter arcs ``bottom``, ``right``, ``top``, ``left`` (Flow's names), each told its
  length, so that the four add up to the ring's exactly.

Edges spread their lanes to the right of their line, so the leftmost lanes line up and the extra
lanes sit on the right. Internal junction lanes are left out (``no-internal-links``): a car moves
from one edge's end straight onto the next edge's start, so distance along the road adds up edge
by edge. The connections are written out, so that an ending lane leads nowhere (SUMO's LC2013 then
plans the strategic changes the traffic needs, and the ego is stranded at its end).
"""

from __future__ import annotations

import math

from highway_sumo.config import RoadConfig

BUILT_IN = ("merge", "lane_drop", "exit", "ring")
RING_EDGES = ("bottom", "right", "top", "left")  # counter-clockwise from the bottom, each a quarter of the ring
RING_ARC_POINTS = 12  # shape points per quarter arc (the drawing only: each edge is told its length)


def main_route(network: str) -> tuple[str, ...]:
    """The ego's default route: along the main road (the exit's: onto the off-ramp)."""
    return {"merge": ("main_in", "merge", "main_out"), "lane_drop": ("before", "after"),
            "exit": ("approach", "decel", "exit")}[network]


def _edge(eid: str, start: str, end: str, lanes: int, road: RoadConfig, shape: str = "") -> str:
    shape = f' shape="{shape}"' if shape else ""
    return (f'    <edge id="{eid}" from="{start}" to="{end}" numLanes="{lanes}" speed="{road.speed_limit_mps:.2f}" '
            f'width="{road.lane_width_m:.2f}"{shape}/>\n')


def _connections(pairs: list[tuple[str, str, int, int]]) -> str:
    rows = "".join(f'    <connection from="{a}" to="{b}" fromLane="{i}" toLane="{j}"/>\n' for a, b, i, j in pairs)
    return f"<connections>\n{rows}</connections>\n"


def _shifted(a: str, b: str, lanes: int, shift: int) -> list[tuple[str, str, int, int]]:
    """Lane i of ``a`` onto lane i + shift of ``b``, for every lane of ``a`` that lands on ``b``."""
    return [(a, b, i, i + shift) for i in range(lanes) if i + shift >= 0]


def _widened_main_road(road: RoadConfig, names: tuple[str, str, str]) -> tuple[list[tuple[str, float, float]], str]:
    """The main road's nodes n0..n3 and its three edges ``names``, the middle one (from junction_at_m,
    auxiliary_lane_m long) with the extra lane on the right: the merge's and the exit's common part."""
    end = road.junction_at_m + road.auxiliary_lane_m
    nodes = [("n0", 0.0, 0.0), ("n1", road.junction_at_m, 0.0), ("n2", end, 0.0), ("n3", road.length_m, 0.0)]
    first, middle, last = names
    edges = (_edge(first, "n0", "n1", road.lanes, road) + _edge(middle, "n1", "n2", road.lanes + 1, road)
             + _edge(last, "n2", "n3", road.lanes, road))
    return nodes, edges


def netconvert_config(basename: str, inputs: tuple[str, ...] = (), processing: tuple[str, ...] = ()) -> str:
    """netconvert's configuration: nodes, edges and the ``inputs`` named (``connection-files``) from
    ``basename``'s files, the ``processing`` options switched on, no turnarounds, no warnings."""
    files = {"node-files": "nod", "edge-files": "edg", "connection-files": "con"}
    rows = "".join(f'        <{key} value="{basename}.{files[key]}.xml"/>\n'
                   for key in ["node-files", "edge-files", *inputs])
    options = "".join(f'        <{key} value="true"/>\n' for key in processing)
    return (
        "<netconvertConfiguration>\n"
        f"    <input>\n{rows}    </input>\n"
        "    <output>\n"
        f'        <output-file value="{basename}.net.xml"/>\n'
        "    </output>\n"
        + (f"    <processing>\n{options}    </processing>\n" if options else "")
        + "    <junctions>\n"
        '        <no-turnarounds value="true"/>\n'
        "    </junctions>\n"
        "    <report>\n"
        '        <no-warnings value="true"/>\n'
        "    </report>\n"
        "</netconvertConfiguration>\n"
    )


def built_in_sources(road: RoadConfig, basename: str) -> dict[str, str]:
    """The nodes, edges, connections and netconvert configuration of ``road.network``, by file name."""
    n, w, length, at = road.lanes, road.lane_width_m, road.length_m, road.junction_at_m
    ramp_y = -n * w  # the ramp's line: its lane's centre lines up with the extra lane's
    side = 25.0  # how far to the side a ramp's far end lies
    if road.network == "merge":
        ramp_start = at - road.ramp_length_m * 0.7
        nodes, edges = _widened_main_road(road, ("main_in", "merge", "main_out"))
        nodes.append(("r0", ramp_start, ramp_y - side))
        edges += _edge("ramp", "r0", "n1", 1, road, f"{ramp_start:.2f},{ramp_y - side:.2f} "
                       f"{at - road.ramp_length_m * 0.3:.2f},{ramp_y:.2f} {at:.2f},{ramp_y:.2f}")
        connections = (_shifted("main_in", "merge", n, 1) + [("ramp", "merge", 0, 0)]
                       + _shifted("merge", "main_out", n + 1, -1))
    elif road.network == "lane_drop":
        nodes = [("n0", 0.0, 0.0), ("n1", at, 0.0), ("n2", length, 0.0)]
        edges = _edge("before", "n0", "n1", n, road) + _edge("after", "n1", "n2", n - 1, road)
        connections = _shifted("before", "after", n, -1)
    elif road.network == "exit":
        end = at + road.auxiliary_lane_m
        ramp_end = end + road.ramp_length_m * 0.7
        nodes, edges = _widened_main_road(road, ("approach", "decel", "main_out"))
        nodes.append(("x1", ramp_end, ramp_y - side))
        edges += _edge("exit", "n2", "x1", 1, road, f"{end:.2f},{ramp_y:.2f} "
                       f"{end + road.ramp_length_m * 0.3:.2f},{ramp_y:.2f} {ramp_end:.2f},{ramp_y - side:.2f}")
        connections = (_shifted("approach", "decel", n, 1) + _shifted("decel", "main_out", n + 1, -1)
                       + [("decel", "exit", 0, 0)])
    elif road.network == "ring":
        return _ring_sources(road, basename)
    else:
        raise ValueError(f"no built-in network {road.network!r} (built in: {', '.join(BUILT_IN)})")
    node_rows = "".join(f'    <node id="{i}" x="{x:.2f}" y="{y:.2f}"/>\n' for i, x, y in nodes)
    netccfg = netconvert_config(basename, ("connection-files",), ("no-internal-links", "offset.disable-normalization"))
    return {
        f"{basename}.nod.xml": f"<nodes>\n{node_rows}</nodes>\n",
        f"{basename}.edg.xml": f"<edges>\n{edges}</edges>\n",
        f"{basename}.con.xml": _connections(connections),
        f"{basename}.netccfg": netccfg,
    }


def _ring_sources(road: RoadConfig, basename: str) -> dict[str, str]:
    """The ring's four nodes on a circle of circumference ``road.length_m`` and its four quarter arcs."""
    radius, quarter = road.length_m / (2 * math.pi), road.length_m / 4
    angles = [-math.pi / 2 + k * math.pi / 2 for k in range(5)]  # bottom, right, top, left, bottom again
    nodes = [(f"n_{name}", radius * math.cos(a), radius * math.sin(a)) for name, a in zip(RING_EDGES, angles)]
    edges = ""
    for k, name in enumerate(RING_EDGES):
        start, end = angles[k], angles[k + 1]
        shape = " ".join(f"{radius * math.cos(start + (end - start) * j / RING_ARC_POINTS):.3f},"
                         f"{radius * math.sin(start + (end - start) * j / RING_ARC_POINTS):.3f}"
                         for j in range(RING_ARC_POINTS + 1))
        edges += _edge(name, nodes[k][0], nodes[(k + 1) % 4][0], 1, road, shape).replace(
            "/>", f' length="{quarter:.4f}"/>')
    node_rows = "".join(f'    <node id="{i}" x="{x:.3f}" y="{y:.3f}"/>\n' for i, x, y in nodes)
    return {
        f"{basename}.nod.xml": f"<nodes>\n{node_rows}</nodes>\n",
        f"{basename}.edg.xml": f"<edges>\n{edges}</edges>\n",
        f"{basename}.netccfg": netconvert_config(basename, (), ("no-internal-links", "offset.disable-normalization")),
    }


def ring_routes() -> dict[str, tuple[str, ...]]:
    """The ring's routes, one lap from each quarter (``ring_bottom``, ...), by id; SUMO repeats them."""
    return {f"ring_{name}": tuple(RING_EDGES[(k + j) % 4] for j in range(4)) for k, name in enumerate(RING_EDGES)}
