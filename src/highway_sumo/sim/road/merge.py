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
        n = self.road.lanes
        nodes, edges = net_xml.widened_main_road(self.road, ("main_in", "merge", "main_out"))
        ramp_node, ramp = net_xml.on_ramp(self.road)
        pairs = (net_xml.shifted("main_in", "merge", n, 1) + [("ramp", "merge", 0, 0)]
                 + net_xml.shifted("merge", "main_out", n + 1, -1))
        return net_xml.plain_xml(basename, [*nodes, ramp_node], edges + ramp, pairs)
