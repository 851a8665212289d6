"""Road kinds: what ``road.network`` picks, one class in one module of sim/road/.

A road kind is a subclass of :class:`RoadKind` with a ``network`` name (the value of ``road.network`` that
picks it), defined in any module of this package. It says how its SUMO network is written (netconvert's
plain-XML sources), the ego's default route on it, the routes its traffic drives (or None: the traffic's
flows, sim/sumo_files.py), how SUMO inserts cars on it, and which :class:`~highway_sumo.sim.road.frame.Road`
gives positions and lanes in its own coordinates (a network's kind subclasses sim/road/network.py's
:class:`NetworkKind`: its road along the ego's route). :func:`road_kind` finds every such class, so that a
new road is one new module (and its name and keys in config/env.py's ``RoadConfig``). The kinds:
``straight`` (frame.py), ``merge`` (merge.py), ``lane_drop`` (lane_drop.py), ``exit`` (exit.py), ``weave``
(weave.py), ``ring`` (ring.py), ``file`` (network.py: a network of the user's).
"""

from __future__ import annotations

from functools import cache
from pathlib import Path

from highway_sumo.config import EnvConfig, RoadConfig
from highway_sumo.sim.by_name import classes_by_name


class RoadKind:
    network: str  # the road.network value that picks the kind (a subclass sets it)
    main_route: tuple[str, ...] = ()  # the ego's route unless road.ego_route gives one (a network's edge ids)
    # SUMO's insertion options: a network's flows enter where SUMO finds room, each lane for itself (eager), and a
    # car that found none in 5 s is dropped, so that a backlog at the road's start never blocks the ego's entry.
    insertion_args: tuple[str, ...] = ("--eager-insert", "true", "--max-depart-delay", "5")

    def __init__(self, road: RoadConfig):
        self.road = road

    @property
    def ego_route(self) -> tuple[str, ...]:
        """The ego's route: ``road.ego_route``, or the kind's main route."""
        return tuple(self.road.ego_route) or self.main_route

    def sources(self, basename: str) -> dict[str, str]:
        """netconvert's plain-XML sources of the network, by file name (sim/road/net_xml.py)."""
        raise NotImplementedError(f"road.network {self.network}: its network is not built from sources")

    def route_rows(self, config: EnvConfig) -> str | None:
        """The ``<route>`` rows the traffic drives, where the kind's traffic is placed on fixed routes; None: the
        traffic enters by the flows of ``traffic.flows`` (sim/sumo_files.py writes them)."""
        return None

    def make_road(self, config: EnvConfig, net_file: Path):
        """The road in its own coordinates (a sim/road/frame.py ``Road``)."""
        raise NotImplementedError(f"road.network {self.network}: no road")


@cache
def road_kinds() -> dict[str, type[RoadKind]]:
    """``road.network`` -> its kind: each RoadKind subclass with a ``network`` name in a module of sim/road/."""
    return classes_by_name(__package__, Path(__file__).parent, "*.py", "network")


def road_kind(road: RoadConfig) -> RoadKind:
    """The kind of ``road`` (its ``road.network``)."""
    return road_kinds()[road.network](road)
