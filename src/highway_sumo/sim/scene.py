"""An episode's start: the traffic source puts its cars on the road, then the road lets the ego in.

``HighwaySimulation.reset`` has one path, whatever the road and the traffic:

1. ``traffic.enter(sim, rng, ego)``: the source's part before the ego is there. A source that places its
   cars (planned, recorded, scripted, the ring's) adds them with :func:`place_cars`; the flows of a network
   run alone for ``traffic.warmup_s``. It returns where the ego starts (a recording says where it was).
2. ``road.enter(sim, ego)``: the ego's entry. A road whose traffic is placed (the straight road, the ring)
   adds the ego beside it and puts everyone on the road in one step at t = 0 (:func:`place_ego`); a network
   lets the ego in at the start of its route, where SUMO finds it a gap.
3. ``traffic.entered(sim, ego)``: what SUMO refuses at insertion (a desired speed above the insertion speed),
   or the ring's warm-up, which the ego drives too. It returns where the ego's episode starts.

``sim`` is the simulation as sim/view.py's ``SimulationView`` shows it (not imported: the roads, which that
view names, import this module).
"""

from __future__ import annotations

from collections.abc import Callable

from highway_sumo.errors import SumoError
from highway_sumo.sim.ego import LANE_CHANGE_MODE_NO_CHECKS, SPEED_MODE_NO_CHECKS
from highway_sumo.sim.sumo_files import EGO_ID, EGO_TYPE, TRAFFIC_TYPE
from highway_sumo.sim.traffic_plan import EgoStart, SpawnedVehicle


def place_cars(sim, cars: list[SpawnedVehicle], added: Callable[[object, SpawnedVehicle], None]) -> None:
    """Add each planned car where the road puts its position (on the road from the next step on); ``added(vehicle,
    car)`` right after each (its lane-change and speed modes)."""
    length = sim.config.road.length_m
    beyond = [c for c in cars if c.position > length]
    if beyond:
        raise SumoError(
            f"{len(beyond)} of {len(cars)} cars do not fit on the road: the last would start at "
            f"{max(c.position for c in beyond):.0f} m but road.length_m is {length:g}; "
            "lower traffic.vehicles (or vehicles_per_lane), raise traffic.density, or lengthen the road"
        )
    v = sim.traci.vehicle
    departs = {car.id: sim.road.depart(car.position) for car in cars}
    for car in cars:
        route, position = departs[car.id]
        v.add(car.id, route, typeID=TRAFFIC_TYPE, departLane=str(car.lane),
              departPos=f"{position:.6f}", departSpeed=f"{car.speed:.6f}")
        added(v, car)
        sim.desired_speed[car.id] = car.desired_speed
    sim.traffic_plan = cars


def take_ego_control(sim) -> None:
    """The ego drives by our lower level alone: no SUMO speed or lane-change checks, its IDM v0 the top speed."""
    v = sim.traci.vehicle
    v.setSpeedMode(EGO_ID, SPEED_MODE_NO_CHECKS)
    v.setLaneChangeMode(EGO_ID, LANE_CHANGE_MODE_NO_CHECKS)
    sim.desired_speed[EGO_ID] = sim.config.ego.max_speed_mps


def place_ego(sim, ego: EgoStart) -> EgoStart:
    """The ego beside the placed cars, and one step that inserts everyone at t = 0 where planned."""
    route, position = sim.road.depart(ego.position)
    sim.traci.vehicle.add(EGO_ID, route, typeID=EGO_TYPE, departLane=str(ego.lane),
                          departPos=f"{position:.6f}", departSpeed=f"{ego.speed:.6f}")
    take_ego_control(sim)
    sim.traci.simulationStep()
    check_all_inserted(sim)
    return ego


def check_all_inserted(sim) -> None:
    """Every placed car and the ego on the road, each where it was planned (else the scenario is thinner)."""
    v, depart, traffic = sim.traci.vehicle, sim.road.depart, sim.traffic_plan
    present = set(v.getIDList())
    missing = [c.id for c in traffic if c.id not in present] + ([EGO_ID] if EGO_ID not in present else [])
    missing += [c.id for c in traffic if c.id in present and abs(v.getLanePosition(c.id) - depart(c.position)[1]) > 1e-3]
    if missing:
        raise SumoError(
            f"SUMO did not insert {len(missing)} of {len(traffic) + 1} vehicles where planned at t = 0 "
            f"({', '.join(missing[:5])}{'...' if len(missing) > 5 else ''}); the scenario would be thinner "
            "than configured: check road.length_m against the traffic count and spacing"
        )
