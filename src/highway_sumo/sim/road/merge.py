"""``road.network: merge`` (highway-env's merge-v0 is the model): an on-ramp joins the main road.

The main road of ``road.lanes`` lanes runs along the x axis, ``road.length_m`` long: edges ``main_in``,
``merge`` and ``main_out``. At ``road.junction_at_m`` the on-ramp (edge ``ramp``, one lane) joins an
acceleration lane, the rightmost lane of ``merge`` (``auxiliary_lane_m`` long), which then ends.
"""

from __future__ import annotations

from highway_sumo.sim.road import net_xml
from highway_sumo.sim.road.network import NetworkKind


class MergeNetwork(NetworkKind):
    network = "merge"
    main_route = ("main_in", "merge", "main_out")

    def sources(self, basename: str) -> dict[str, str]:
        road, n = self.road, self.road.lanes
        at, ramp_y, side = road.junction_at_m, net_xml.ramp_y(road), net_xml.RAMP_SIDE_M
        ramp_start = at - road.ramp_length_m * 0.7
        nodes, edges = net_xml.widened_main_road(road, ("main_in", "merge", "main_out"))
        nodes.append(("r0", ramp_start, ramp_y - side))
        edges += net_xml.edge("ramp", "r0", "n1", 1, road, f"{ramp_start:.2f},{ramp_y - side:.2f} "
                              f"{at - road.ramp_length_m * 0.3:.2f},{ramp_y:.2f} {at:.2f},{ramp_y:.2f}")
        pairs = (net_xml.shifted("main_in", "merge", n, 1) + [("ramp", "merge", 0, 0)]
                 + net_xml.shifted("merge", "main_out", n + 1, -1))
        return net_xml.plain_xml(basename, nodes, edges, pairs)
