"""``road.network: weave``: an on-ramp and an off-ramp joined by one auxiliary lane, a weaving section.

The main road of ``road.lanes`` lanes is ``main_in``, ``weave`` and ``main_out``. At ``road.junction_at_m``
the on-ramp (edge ``ramp``, one lane) joins the rightmost lane of ``weave``, which runs ``auxiliary_lane_m``
beside the main road and then leaves it as the off-ramp ``exit``: the ramp's cars must change left across
the cars that change right to reach the exit, within one lane's length (HCM's one-sided ramp weave). The
ego's route stays on the main road (a task may give it the ramp or the exit: ``road.ego_route``).
"""

from __future__ import annotations

from highway_sumo.sim.road import net_xml
from highway_sumo.sim.road.network import NetworkKind


class WeaveNetwork(NetworkKind):
    network = "weave"
    main_route = ("main_in", "weave", "main_out")

    def sources(self, basename: str) -> dict[str, str]:
        n = self.road.lanes
        nodes, edges = net_xml.widened_main_road(self.road, ("main_in", "weave", "main_out"))
        (ramp_node, ramp), (exit_node, exit_edge) = net_xml.on_ramp(self.road), net_xml.off_ramp(self.road)
        pairs = (net_xml.shifted("main_in", "weave", n, 1) + [("ramp", "weave", 0, 0)]
                 + net_xml.shifted("weave", "main_out", n + 1, -1) + [("weave", "exit", 0, 0)])
        return net_xml.plain_xml(basename, [*nodes, ramp_node, exit_node], edges + ramp + exit_edge, pairs)
