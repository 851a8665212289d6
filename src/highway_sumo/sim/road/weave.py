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
        road, n = self.road, self.road.lanes
        at, ramp_y, side = road.junction_at_m, net_xml.ramp_y(road), net_xml.RAMP_SIDE_M
        end = at + road.auxiliary_lane_m
        ramp_start, ramp_end = at - road.ramp_length_m * 0.7, end + road.ramp_length_m * 0.7
        nodes, edges = net_xml.widened_main_road(road, ("main_in", "weave", "main_out"))
        nodes += [("r0", ramp_start, ramp_y - side), ("x1", ramp_end, ramp_y - side)]
        edges += net_xml.edge("ramp", "r0", "n1", 1, road, f"{ramp_start:.2f},{ramp_y - side:.2f} "
                              f"{at - road.ramp_length_m * 0.3:.2f},{ramp_y:.2f} {at:.2f},{ramp_y:.2f}")
        edges += net_xml.edge("exit", "n2", "x1", 1, road, f"{end:.2f},{ramp_y:.2f} "
                              f"{end + road.ramp_length_m * 0.3:.2f},{ramp_y:.2f} {ramp_end:.2f},{ramp_y - side:.2f}")
        pairs = (net_xml.shifted("main_in", "weave", n, 1) + [("ramp", "weave", 0, 0)]
                 + net_xml.shifted("weave", "main_out", n + 1, -1) + [("weave", "exit", 0, 0)])
        return net_xml.plain_xml(basename, nodes, edges, pairs)
