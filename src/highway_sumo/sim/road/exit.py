"""``road.network: exit`` (highway-env's exit-v0 is the model): a deceleration lane leads to an off-ramp.

The main road of ``road.lanes`` lanes is ``approach``, ``decel`` and ``main_out``; from
``road.junction_at_m`` the rightmost lane of ``decel`` (``auxiliary_lane_m`` long) leads to the off-ramp
``exit``. The ego's route takes the exit.
"""

from __future__ import annotations

from highway_sumo.sim.road import net_xml
from highway_sumo.sim.road.network import NetworkKind


class ExitNetwork(NetworkKind):
    network = "exit"
    main_route = ("approach", "decel", "exit")

    def sources(self, basename: str) -> dict[str, str]:
        n = self.road.lanes
        nodes, edges = net_xml.widened_main_road(self.road, ("approach", "decel", "main_out"))
        exit_node, exit_edge = net_xml.off_ramp(self.road)
        pairs = (net_xml.shifted("approach", "decel", n, 1) + net_xml.shifted("decel", "main_out", n + 1, -1)
                 + [("decel", "exit", 0, 0)])
        return net_xml.plain_xml(basename, [*nodes, exit_node], edges + exit_edge, pairs)
