"""Netconvert's plain-XML sources, the parts the road kinds (sim/road/kind.py) write their networks with.

Edges spread their lanes to the right of their line, so the leftmost lanes line up and the extra
lanes sit on the right. Internal junction lanes are left out (``no-internal-links``): a car moves
from one edge's end straight onto the next edge's start, so distance along the road adds up edge
by edge. The connections are written out, so that an ending lane leads nowhere (SUMO's LC2013 then
plans the strategic changes the traffic needs, and the ego is stranded at its end).
"""

from __future__ import annotations

from highway_sumo.config import RoadConfig

RAMP_SIDE_M = 25.0  # how far to the side a ramp's far end lies


def ramp_y(road: RoadConfig) -> float:
    """A ramp's line: its lane's centre lines up with the main road's extra lane's."""
    return -road.lanes * road.lane_width_m


def edge(eid: str, start: str, end: str, lanes: int, road: RoadConfig, shape: str = "") -> str:
    shape = f' shape="{shape}"' if shape else ""
    return (f'    <edge id="{eid}" from="{start}" to="{end}" numLanes="{lanes}" speed="{road.speed_limit_mps:.2f}" '
            f'width="{road.lane_width_m:.2f}"{shape}/>\n')


def connections(pairs: list[tuple[str, str, int, int]]) -> str:
    rows = "".join(f'    <connection from="{a}" to="{b}" fromLane="{i}" toLane="{j}"/>\n' for a, b, i, j in pairs)
    return f"<connections>\n{rows}</connections>\n"


def shifted(a: str, b: str, lanes: int, shift: int) -> list[tuple[str, str, int, int]]:
    """Lane i of ``a`` onto lane i + shift of ``b``, for every lane of ``a`` that lands on ``b``."""
    return [(a, b, i, i + shift) for i in range(lanes) if i + shift >= 0]


def widened_main_road(road: RoadConfig, names: tuple[str, str, str]) -> tuple[list[tuple[str, float, float]], str]:
    """The main road's nodes n0..n3 and its three edges ``names``, the middle one (from junction_at_m,
    auxiliary_lane_m long) with the extra lane on the right: the merge's, the exit's and the weave's common part."""
    end = road.junction_at_m + road.auxiliary_lane_m
    nodes = [("n0", 0.0, 0.0), ("n1", road.junction_at_m, 0.0), ("n2", end, 0.0), ("n3", road.length_m, 0.0)]
    first, middle, last = names
    edges = (edge(first, "n0", "n1", road.lanes, road) + edge(middle, "n1", "n2", road.lanes + 1, road)
             + edge(last, "n2", "n3", road.lanes, road))
    return nodes, edges


def on_ramp(road: RoadConfig) -> tuple[tuple[str, float, float], str]:
    """The on-ramp ``ramp`` (one lane) from its far end ``r0`` to the junction ``n1`` (widened_main_road's):
    its node and its edge, curving in onto the extra lane's line."""
    at, y, side = road.junction_at_m, ramp_y(road), RAMP_SIDE_M
    start = at - road.ramp_length_m * 0.7
    return ("r0", start, y - side), edge("ramp", "r0", "n1", 1, road, f"{start:.2f},{y - side:.2f} "
                                         f"{at - road.ramp_length_m * 0.3:.2f},{y:.2f} {at:.2f},{y:.2f}")


def off_ramp(road: RoadConfig) -> tuple[tuple[str, float, float], str]:
    """The off-ramp ``exit`` (one lane) from the extra lane's end ``n2`` (widened_main_road's) to its far end
    ``x1``: its node and its edge, curving away."""
    end, y, side = road.junction_at_m + road.auxiliary_lane_m, ramp_y(road), RAMP_SIDE_M
    far = end + road.ramp_length_m * 0.7
    return ("x1", far, y - side), edge("exit", "n2", "x1", 1, road, f"{end:.2f},{y:.2f} "
                                       f"{end + road.ramp_length_m * 0.3:.2f},{y:.2f} {far:.2f},{y - side:.2f}")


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


def plain_xml(basename: str, nodes: list[tuple[str, float, float]], edges: str,
              pairs: list[tuple[str, str, int, int]]) -> dict[str, str]:
    """A network's nodes, edges, connections and netconvert configuration, by file name."""
    node_rows = "".join(f'    <node id="{i}" x="{x:.2f}" y="{y:.2f}"/>\n' for i, x, y in nodes)
    netccfg = netconvert_config(basename, ("connection-files",), ("no-internal-links", "offset.disable-normalization"))
    return {
        f"{basename}.nod.xml": f"<nodes>\n{node_rows}</nodes>\n",
        f"{basename}.edg.xml": f"<edges>\n{edges}</edges>\n",
        f"{basename}.con.xml": connections(pairs),
        f"{basename}.netccfg": netccfg,
    }
