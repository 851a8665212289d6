"""What the traffic sources and ego drivers may see and do of the simulation, and no more.

The strategies (sim/traffic_source.py, sim/ego_driver.py, sim/scripted_traffic.py,
sim/recorded_traffic.py) are chosen by the simulation and called by it at every step; they
read its clock, the lane changes under way and the ego's targets, take a snapshot, and ask for
lane changes. Typed against this protocol, none of them imports sim/simulation.py, so the
simulation depends on them and not the other way round.
"""

from __future__ import annotations

from typing import Any, Protocol

from highway_sumo.config import EnvConfig
from highway_sumo.sim.controlled_cars import ControlledCars
from highway_sumo.sim.ego import LaneChange
from highway_sumo.sim.road.frame import Road
from highway_sumo.sim.snapshot import TrafficSnapshot
from highway_sumo.sim.traffic_plan import SpawnedVehicle


class SimulationView(Protocol):
    config: EnvConfig
    step_index: int  # simulation steps since reset
    maneuvers: dict[str, LaneChange]  # the lane changes under way, by vehicle
    target_lane: int  # the ego's, as the upper level set it
    target_speed: float
    target_accel: float | None  # an acceleration action's, which replaces the speed control; None: none
    road: Road  # the road's coordinates (sim/road/frame.py): the straight road or a network's
    # the episode's start (sim/scene.py): each car's IDM v0 (the ego's its top speed), the cars a source placed
    desired_speed: dict[str, float]
    traffic_plan: list[SpawnedVehicle]
    controlled: ControlledCars  # the cars a policy drives besides the ego (sim/controlled_cars.py)

    @property
    def traci(self) -> Any:
        """libsumo, or the TraCI connection of this simulation's SUMO program."""

    @property
    def time(self) -> float:
        """Seconds since the episode began."""

    def snapshot(self) -> TrafficSnapshot:
        """Every vehicle's state now."""

    def start_lane_change(self, vid: str, from_lane: int, to_lane: int, duration_s: float | None = None) -> None:
        """Begin a lane change of ``vid`` (traffic: SUMO's changeLane; its lateral duration if given)."""
