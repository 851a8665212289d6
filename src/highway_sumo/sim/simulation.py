"""The highway co-simulation: SUMO, a traffic source and an ego driver, stepped together.

This is the whole ``sim`` layer behind one object. The environment resets it, gives the ego a
target lane and speed (or lets the reference model drive), and advances it a number of
simulation steps; it reports collisions, arrival and the state of every vehicle. What varies is an
object chosen at construction: the road (sim/road/), the traffic source (sim/traffic_source.py) and
the ego driver (agent or reference, sim/ego_driver.py). An episode starts by one path whatever they are:
the traffic source and the road each own their part of it (sim/scene.py).
"""

from __future__ import annotations

import math
from contextlib import contextmanager
from dataclasses import dataclass, field
from itertools import repeat
from pathlib import Path

import numpy as np

from highway_sumo.config import EnvConfig
from highway_sumo.errors import SumoError
from highway_sumo.sim.ego import EgoLowLevel, LaneChange
from highway_sumo.sim.controlled_cars import ControlledCars
from highway_sumo.sim.ego_driver import make_ego_driver
from highway_sumo.sim.episode_files import EpisodeFiles
from highway_sumo.sim.idm import Idm
from highway_sumo.sim.mobil import Mobil
from highway_sumo.sim.sumo_files import EGO_ID, scenario_files
from highway_sumo.sim.road.frame import VehicleReads
from highway_sumo.sim.road.kind import road_kind
from highway_sumo.sim.rss import Rss
from highway_sumo.sim.safety import SafetyMonitor
from highway_sumo.sim.session import FastCalls, SumoSession, sumo_arguments
from highway_sumo.sim.snapshot import TrafficSnapshot, VehicleState
from highway_sumo.sim.traffic_plan import EgoStart, SpawnedVehicle
from highway_sumo.sim.traffic_source import make_traffic_source
from highway_sumo.sim.vehicle_table import VehicleTable


SUMO_EXCEPTIONS = ("TraCIException", "FatalTraCIError")  # libsumo's and TraCI's, by name (two modules)


@contextmanager
def sumo_errors_named(doing: str):
    """SUMO refusing the scenario (a flow's route that does not connect, a departLane beyond an edge's
    lanes, ...) as one SumoError that says what SUMO said, not a traceback of libsumo's."""
    try:
        yield
    except Exception as err:
        if type(err).__name__ not in SUMO_EXCEPTIONS:
            raise
        raise SumoError(f"SUMO refused the scenario while {doing}: {err} (the network, traffic.flows, "
                        "traffic.routes_file or the ego's start and route)") from None


@dataclass(frozen=True)
class Collision:
    partner: str
    kind: str  # SUMO's collision type: "collision" (rear-end), "side", ...
    ego_is_collider: bool
    time: float


@dataclass
class AdvanceResult:
    steps: int = 0
    collision: Collision | None = None
    arrived: bool = False
    stranded: bool = False  # a network's: the ego reached the end of a lane that does not lead along its route
    lane_changes: list[tuple[int, int]] = field(default_factory=list)  # (from, to) lanes
    accelerations: list[float] = field(default_factory=list)


class HighwaySimulation:
    def __init__(self, config: EnvConfig, fcd_output: str | Path | None = None, gui: bool = False,
                 measure_safety: bool = False, measure_forced_braking: bool = False,
                 measure_rear_braking: bool = False):
        """``measure_safety``: every measure of sim/safety.py at every step; ``measure_forced_braking``
        (training's reward.forced_braking_weight): only the braking forced on others, read only in the
        window after an ego lane change; ``measure_rear_braking`` (reward.rear_braking_weight): every
        measure at every step, as the braking asked of the car behind needs."""
        self.config = config
        self.episode_files = EpisodeFiles(fcd_output, config.sumo.ssm_output)
        self.files = scenario_files(config)
        self.road = road_kind(config.road).make_road(config, self.files.net)  # positions, lanes in its own terms
        self.session = SumoSession(config.sumo.backend, gui=gui)
        self.idm = Idm(config)
        # Off by default: it reads every vehicle at every step (a critical scenario's measures).
        every_step = measure_safety or measure_rear_braking
        self.safety = (SafetyMonitor(config, self.idm, forced_braking_only=not every_step)
                       if every_step or measure_forced_braking else None)
        self.mobil = Mobil(config, self.idm)
        self.rss = Rss.of(config)
        self.low = EgoLowLevel(config)
        self.dt = config.simulation.step_s
        self.traffic = make_traffic_source(config, self.mobil)
        self.driver = make_ego_driver(config, self.mobil, self.low, self.traffic)
        self.episode = 0
        self.controlled = ControlledCars()  # the cars a policy drives besides the ego (mixed autonomy)
        self._calls = FastCalls()
        self._sharing_reads = False  # inside one_read_per_instant()
        self._reset_state()

    @property
    def traci(self):
        """libsumo, or the TraCI connection of this simulation's SUMO program."""
        return self.session.traci

    def _reset_state(self) -> None:
        self.step_index = 0
        self._reads: VehicleReads | None = None  # this instant's, within one_read_per_instant()
        self._sideways: tuple | None = None  # (reads, lateral positions, lateral speeds) of those reads
        self.desired_speed: dict[str, float] = {}
        self.maneuvers: dict[str, LaneChange] = {}
        # per vehicle, (start step, target lane) of each lane change it began: fault and forced braking
        self.lane_change_starts: dict[str, list[tuple[int, int]]] = {}
        self.traffic_plan: list[SpawnedVehicle] = []
        self.controlled.reset()
        self.road.start_episode()
        self.target_lane = 0
        self.target_speed = 0.0
        self.target_accel: float | None = None
        self.ego_start = 0.0
        self.ego_speed_sum = 0.0  # over simulation steps since reset, for the time-averaged speed
        if self.safety is not None:
            self.safety.reset()

    # ----------------------------------------------------------------------------- reset
    def reset(self, rng: np.random.Generator, seed: int | None = None) -> None:
        """A new episode drawn from ``rng``; ``seed`` (the env's reset seed) only names the FCD file."""
        with sumo_errors_named("starting the episode"):
            self._reset(rng, seed)

    def _reset(self, rng: np.random.Generator, seed: int | None = None) -> None:
        cfg = self.config
        sumo_seed = int(rng.integers(2**31 - 1))
        self.episode += 1
        fcd, ssm = self.episode_files.begin(self.episode, seed)
        self.session.load(sumo_arguments(cfg, self.files, sumo_seed, fcd, ssm))
        self.episode_files.loaded()  # the load closed the episode before's FCD
        self._reset_state()
        ego = EgoStart(cfg.ego_start_lane, cfg.ego.start_position_m + cfg.vehicle.length_m,
                       float(rng.uniform(*cfg.ego.initial_speed_mps)))
        # the scene (sim/scene.py): the traffic's part, the ego's entry, what the traffic does once it is in
        ego = self.traffic.enter(self, rng, ego)
        ego = self.road.enter(self, ego)
        ego = self.traffic.entered(self, ego)
        self.ego_start, self.target_lane, self.target_speed = ego.position, ego.lane, ego.speed

    # ----------------------------------------------------------------------------- state
    @property
    def time(self) -> float:
        """Seconds since the episode began (SUMO's clock is one step ahead: reset inserts at t = 0)."""
        return self.step_index * self.dt

    def ego_lane(self) -> int:
        """The ego's road lane (0 = the road's rightmost)."""
        return self.road.lane(self.traci.vehicle, EGO_ID)

    def ego_route_debt(self) -> tuple[int, float]:
        """The lane changes the ego still owes its route (how many lanes its lane is from the nearest that leads
        on) and how far ahead its lane stops leading on (0 and inf where it leads to the route's end)."""
        v = self.traci.vehicle
        ahead, offset = self.road.lane_ends(v, EGO_ID).get(self.road.lane(v, EGO_ID), (math.inf, 0))
        return abs(int(offset)), float(ahead)

    def ego_lane_from_right(self) -> int:
        """The ego's lane counted from the rightmost lane of its edge that leads on along its route (the
        reward's lane term; on the straight road SUMO's lane index)."""
        return self.road.lane_from_right(self.traci.vehicle, EGO_ID)

    def ego_lane_bounds(self) -> tuple[int, int]:
        """The lowest and highest road lane where the ego is now."""
        return self.road.lane_bounds(self.traci.vehicle, EGO_ID)

    def ego_speed(self) -> float:
        return self.traci.vehicle.getSpeed(EGO_ID)

    def ego_position(self) -> float:
        return self.road.position(self.traci.vehicle, EGO_ID)

    def ego_distance(self) -> float:
        return self.ego_position() - self.ego_start

    def ego_mean_speed(self) -> float:
        """Time-averaged ego speed since reset (the speeds after each simulation step)."""
        return self.ego_speed_sum / self.step_index if self.step_index else self.ego_speed()

    def ego_changing_lane(self) -> bool:
        return EGO_ID in self.maneuvers

    def unsafe_ego_lanes(self) -> tuple[frozenset[int], frozenset[int]]:
        """From one snapshot, the adjacent lanes the ego may not safely move into now: those MOBIL's
        safety criterion (3) forbids, and those plus the ones where the ego itself would brake
        harder than b_safe behind its new leader."""
        snap = self.snapshot()
        ego = snap.by_id[EGO_ID]
        low, high = self.ego_lane_bounds()
        targets = [t for t in (ego.lane - 1, ego.lane + 1) if low <= t <= high]
        refused = frozenset(t for t in targets if not self.mobil.is_safe(snap, EGO_ID, t))
        ego_brakes = frozenset(t for t in targets if self.mobil.brakes_behind(snap, EGO_ID, t))
        return refused, refused | ego_brakes

    def rss_unsafe_ego_lanes(self) -> frozenset[int]:
        """The adjacent lanes the safety layer refuses the ego now (``lane_change_safety: mobil_and_rss``): where
        the new follower would brake harder than ``safety_layer.follower_braking_mps2`` by IDM, or RSS's safe
        distance fails to the new leader or for the new follower."""
        snap, rss = self.snapshot(), self.rss
        ego = snap.by_id[EGO_ID]
        low, high = self.ego_lane_bounds()
        refused = set()
        for target in (t for t in (ego.lane - 1, ego.lane + 1) if low <= t <= high):
            leader = snap.leader(target, ego.position, exclude=EGO_ID)
            follower = snap.follower(target, ego.position, exclude=EGO_ID)
            if (not self.mobil.is_safe(snap, EGO_ID, target, self.config.safety_layer.follower_braking_mps2)
                    or (leader is not None and snap.gap(ego, leader) < rss.distance(ego.speed, leader.speed))
                    or (follower is not None and snap.gap(follower, ego) < rss.distance(follower.speed, ego.speed))):
                refused.add(target)
        return frozenset(refused)

    def ego_lane_change_recent(self, within_s: float) -> bool:
        """Whether the ego began a lane change within the last ``within_s`` seconds."""
        starts = self.lane_change_starts.get(EGO_ID)
        return bool(starts) and (self.step_index - starts[-1][0]) * self.dt < within_s - 1e-9

    @contextmanager
    def one_read_per_instant(self):
        """Within it, the snapshots and the vehicle table of one instant share one read of every vehicle
        (each simulation step forgets it, and so do the traffic's commands, which may take cars off).
        Outside it each call reads SUMO anew, so that a command given in between (a moveTo) is seen."""
        sharing, self._sharing_reads = self._sharing_reads, True
        try:
            yield
        finally:
            self._sharing_reads, self._reads = sharing, None

    def _vehicle_reads(self) -> VehicleReads:
        """Every vehicle's road lane, position and speed now."""
        if self._reads is not None:
            return self._reads
        reads = self.road.read(self.traci.vehicle)
        if self._sharing_reads:
            self._reads = reads
        return reads

    def snapshot(self) -> TrafficSnapshot:
        reads = self._vehicle_reads()
        desired = self.road.desired_speeds(self.traci.vehicle, reads.ids, self.desired_speed)
        # tuple.__new__ builds the named tuples without a Python frame each (half the time of VehicleState(...))
        states = map(tuple.__new__, repeat(VehicleState), zip(reads.ids, reads.lane, reads.position, reads.speed, desired))
        lanes = {vid: (m.from_lane, m.to_lane) for vid, m in self.maneuvers.items()}
        return TrafficSnapshot(states, self.road.lanes, self.config.vehicle.length_m, lanes)

    def _sideways_reads(self, reads: VehicleReads) -> tuple[list[float], list[float]]:
        """Each vehicle of ``reads``: its lateral position and lateral speed, read once per read of the
        vehicles (so that within one_read_per_instant the tables of several cars share them)."""
        if self._sideways is not None and self._sideways[0] is reads:
            return self._sideways[1], self._sideways[2]
        v = self.traci.vehicle
        (lateral_speed,) = self._calls(v, "getLateralSpeed")
        lateral, speeds = self.road.lateral(v, reads), [lateral_speed(i) for i in reads.ids]
        self._sideways = (reads, lateral, speeds) if self._sharing_reads else None
        return lateral, speeds

    def vehicle_table(self, seen_from: str = EGO_ID) -> VehicleTable:
        """Every vehicle now, row 0 the ego; or ``seen_from``, another car on the ego's route, in row 0 and
        its lanes' ends (a controlled car of env/controlled_share.py)."""
        v, reads = self.traci.vehicle, self._vehicle_reads()
        ids = reads.ids
        rows = list(range(len(ids)))  # the ego (or seen_from) first, then SUMO's order
        if seen_from in ids:
            first = ids.index(seen_from)
            rows = [first] + rows[:first] + rows[first + 1:]
        lateral, lateral_speed = self._sideways_reads(reads)
        ends = {k: end for k, (end, _) in self.road.lane_ends(v, seen_from).items() if end < math.inf}
        return VehicleTable(
            ids=[ids[k] for k in rows],
            x=np.array([reads.position[k] for k in rows], dtype=np.float64),
            lateral=np.array([lateral[k] for k in rows], dtype=np.float64),
            vx=np.array([reads.speed[k] for k in rows], dtype=np.float64),
            vy=np.array([lateral_speed[k] for k in rows], dtype=np.float64),
            lane=np.array([reads.lane[k] for k in rows], dtype=np.int64),
            lane_end=ends,
        )

    # ----------------------------------------------------------------------------- control
    def set_ego_targets(self, target_lane: int, target_speed: float, target_accel: float | None = None) -> None:
        """The upper level's targets; ``target_accel`` (an acceleration action) replaces the speed control."""
        self.target_lane, self.target_speed, self.target_accel = target_lane, target_speed, target_accel

    def start_lane_change(self, vid: str, from_lane: int, to_lane: int, duration_s: float | None = None) -> None:
        """A lane change of ``duration_s`` (default ``simulation.lane_change_duration_s``; another needs the
        vehicle's lateral speed limit set to match, as scripted actors do)."""
        sim = self.config.simulation
        duration_s = sim.lane_change_duration_s if duration_s is None else duration_s
        self.road.change_lane(self.traci.vehicle, vid, to_lane, duration_s)
        self.maneuvers[vid] = LaneChange(from_lane, to_lane, self.step_index + self.config.steps_of(duration_s),
                                         self.step_index)
        self.lane_change_starts.setdefault(vid, []).append((self.step_index, to_lane))

    def advance(self, steps: int) -> AdvanceResult:
        """Run ``steps`` simulation steps; stops early on an ego collision or arrival."""
        with self.one_read_per_instant(), sumo_errors_named("running the episode"):
            return self._advance(steps)

    def _advance(self, steps: int) -> AdvanceResult:
        v, out = self.traci.vehicle, AdvanceResult()
        road, destination = self.road, self.road.destination
        get_speed, set_speed = self._calls(v, "getSpeed", "setSpeed")
        speed = get_speed(EGO_ID)  # nothing but a step changes it: read once a step
        for _ in range(steps):
            snap = self.snapshot() if self.driver.needs_snapshot else None
            snap = self.traffic.steer(self, snap)
            self._reads = None  # the traffic's commands may have taken cars off
            self.target_lane, accel = self.driver.control(self, snap, speed)
            if EGO_ID not in self.maneuvers:
                lane = road.lane(v, EGO_ID)
                if self.target_lane != lane:
                    self.start_lane_change(EGO_ID, lane, self.target_lane)
                    out.lane_changes.append((lane, self.target_lane))
            set_speed(EGO_ID, self.low.next_speed(speed, accel))
            self.traci.simulationStep()
            self._reads = None
            self.step_index += 1
            if self.controlled.targets:
                self.controlled.note_collisions(self.traci.simulation)
            # Forget a finished lane change at once, so that the next meta-action may start another.
            for vid in [vid for vid, m in self.maneuvers.items() if m.end_step <= self.step_index]:
                del self.maneuvers[vid]
            speed = get_speed(EGO_ID)
            self.ego_speed_sum += speed
            out.steps += 1
            out.accelerations.append(accel)
            out.collision = self._ego_collision()
            if self.safety is not None:
                self._measure_safety(out.collision)
            if out.collision is not None:
                break
            if road.position(v, EGO_ID) >= destination:
                out.arrived = True
                break
            if road.entered_edge(v, EGO_ID):
                self._follow_edges(v)
            if road.lane_end_ahead(v, EGO_ID) <= self.config.road.lane_end_margin_m:
                out.stranded = True
                break
        return out

    def _follow_edges(self, v) -> None:
        """A lane change under way names its lane in the numbering of the edge it began on: onto a new
        edge, say it again in the new edge's (the road lane stays)."""
        change = self.maneuvers.get(EGO_ID)
        if change is not None:
            left_s = (change.end_step - self.step_index) * self.dt
            self.road.change_lane(v, EGO_ID, change.to_lane, max(left_s, self.dt))

    def _measure_safety(self, collision: Collision | None) -> None:
        changing = self.maneuvers.get(EGO_ID)
        ego_changes = self.lane_change_starts.get(EGO_ID, [])
        if self.safety.forced_braking_only and not self.safety.in_window(self.step_index, ego_changes):
            return  # nothing to read: the snapshot is what costs
        self.safety.observe(self.snapshot(), self.step_index, self.traci.vehicle,
                            changing.to_lane if changing else None, ego_changes)
        if collision is not None:
            self.safety.collided(collision.kind, collision.ego_is_collider, self.step_index, ego_changes,
                                 self.lane_change_starts.get(collision.partner, []))

    def _ego_collision(self) -> Collision | None:
        sim = self.traci.simulation
        if sim.getCollidingVehiclesNumber() == 0:
            return None
        for c in sim.getCollisions():
            if EGO_ID in (c.collider, c.victim):
                collider = c.collider == EGO_ID
                return Collision(c.victim if collider else c.collider, c.type, collider, self.time)
        return None

    def close(self) -> None:
        self.session.close()
        self.episode_files.close()
