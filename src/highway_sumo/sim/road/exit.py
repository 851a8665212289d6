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
        road, n = self.road, self.road.lanes
        ramp_y, side = net_xml.ramp_y(road), net_xml.RAMP_SIDE_M
        end = road.junction_at_m + road.auxiliary_lane_m
        ramp_end = end + road.ramp_length_m * 0.7
        nodes, edges = net_xml.widened_main_road(road, ("approach", "decel", "main_out"))
        nodes.append(("x1", ramp_end, ramp_y - side))
        edges += net_xml.edge("exit", "n2", "x1", 1, road, f"{end:.2f},{ramp_y:.2f} "
                              f"{end + road.ramp_length_m * 0.3:.2f},{ramp_y:.2f} {ramp_end:.2f},{ramp_y - side:.2f}")
        pairs = (net_xml.shifted("approach", "decel", n, 1) + net_xml.shifted("decel", "main_out", n + 1, -1)
                 + [("decel", "exit", 0, 0)])
        return net_xml.plain_xml(basename, nodes, edges, pairs)
