"""``road.network: lane_drop``: the main road loses its rightmost lane.

The rightmost of the ``road.lanes`` lanes of edge ``before`` ends at ``road.junction_at_m``; ``after``
has one lane fewer, to ``road.length_m``.
"""

from __future__ import annotations

from highway_sumo.sim.road import net_xml
from highway_sumo.sim.road.network import NetworkKind


class LaneDropNetwork(NetworkKind):
    network = "lane_drop"
    main_route = ("before", "after")

    def sources(self, basename: str) -> dict[str, str]:
        road, n, at = self.road, self.road.lanes, self.road.junction_at_m
        nodes = [("n0", 0.0, 0.0), ("n1", at, 0.0), ("n2", road.length_m, 0.0)]
        edges = net_xml.edge("before", "n0", "n1", n, road) + net_xml.edge("after", "n1", "n2", n - 1, road)
        return net_xml.plain_xml(basename, nodes, edges, net_xml.shifted("before", "after", n, -1))
