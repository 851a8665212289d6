"""The env config: the highway scenario (road, simulation, traffic, ego, observation, reward, SUMO).

Every model parameter lives here. The defaults are the paper scenario (Liao et al., section II and
III.D); ``configs/env/paper.yaml`` spells the same values out and a test keeps the two identical.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any, Literal, Mapping

import yaml
from pydantic import Field, ValidationError, field_validator, model_validator

from highway_sumo.config.loader import (
    Bool, Int, Section, _merge, _range_ok, config_path, format_validation_error, load_yaml,
)
from highway_sumo.errors import ConfigError


class RoadConfig(Section):
    """The road: the paper's straight highway of one edge (``network: straight``), a built-in network
    made with netconvert (``merge``, ``lane_drop``, ``exit``, ``weave``, ``ring``: each a road kind in its
    module of sim/road/, sim/road/kind.py) or a SUMO network of your own (``file``: ``net_file`` and ``ego_route``).
    SUMO lane 0 is the rightmost."""

    network: Literal["straight", "merge", "lane_drop", "exit", "weave", "ring", "file"] = Field(
        "straight", description="straight: one edge of `lanes` lanes; merge: an on-ramp with an acceleration lane; "
        "lane_drop: the rightmost lane ends; exit: a deceleration lane and an off-ramp; weave: an on-ramp whose "
        "auxiliary lane becomes an off-ramp; ring: a closed one-lane "
        "ring of length_m around (traffic.source ring; the ego never arrives); file: net_file"
    )
    net_file: str | None = Field(None, description="network file: a SUMO .net.xml (a path, or relative to the "
                                 "working directory)")
    ego_route: tuple[str, ...] = Field(
        (), description="the ego's route, edge ids in driving order (network file: needed; built-in networks: "
        "empty = along the main road; merge: [ramp, merge, main_out] makes the ego merge itself)"
    )
    lanes: Int = Field(3, ge=1, le=8, description="lanes of the straight road, or of a built-in network's main road")
    length_m: float = Field(5000.0, gt=100, description="length of the straight road or a built-in main road")
    lane_width_m: float = Field(4.0, gt=2, le=6)
    speed_limit_mps: float = Field(50.0, gt=0, description="above every desired speed, so IDM's v0 rules")
    destination_m: float | None = Field(
        None, gt=0, description="ego arrival position along the road (along its route on a network); null = 50 m "
        "before its end"
    )
    junction_at_m: float = Field(600.0, gt=0, description="built-in networks: where the on-ramp joins, the lane "
                                 "ends or the deceleration lane begins, along the main road")
    auxiliary_lane_m: float = Field(250.0, gt=10, description="merge: the acceleration lane's length; exit: the "
                                    "deceleration lane's")
    ramp_length_m: float = Field(300.0, gt=10, description="merge, exit: the ramp's length")
    lane_end_margin_m: float = Field(
        5.0, gt=0, description="networks: the ego is stranded (the episode ends) this close to the end of a lane "
        "that does not lead along its route: a merge, a lane drop or an exit missed"
    )

    @model_validator(mode="after")
    def _destination_on_road(self) -> "RoadConfig":
        if self.network == "straight" and self.destination_m is not None and self.destination_m > self.length_m:
            raise ValueError(f"destination_m {self.destination_m} lies beyond length_m {self.length_m}")
        if self.network == "file" and (not self.net_file or not self.ego_route):
            raise ValueError("network file needs net_file (a .net.xml) and ego_route (its edge ids, in driving order)")
        if self.network != "file" and self.net_file:
            raise ValueError(f"net_file belongs to network file (network is {self.network})")
        if self.network in ("merge", "lane_drop", "exit", "weave"):
            end = self.junction_at_m + (0.0 if self.network == "lane_drop" else self.auxiliary_lane_m)
            if end > self.length_m - 100:
                raise ValueError(f"network {self.network}: junction_at_m + auxiliary_lane_m ({end:g} m) must end 100 m "
                                 f"before length_m ({self.length_m:g})")
        if self.network == "lane_drop" and self.lanes < 2:
            raise ValueError("network lane_drop needs lanes of at least 2 (one of them ends)")
        if self.network in ("straight", "ring") and self.ego_route:
            raise ValueError(f"ego_route belongs to a network of routes (the {self.network} road has one)")
        if self.network == "ring" and self.lanes != 1:
            raise ValueError(f"network ring has one lane: set lanes to 1 (it is {self.lanes})")
        if self.network == "ring" and self.destination_m is not None:
            raise ValueError("network ring has no destination: an episode ends at simulation.episode_s (drop "
                             "destination_m)")
        return self

    @property
    def destination(self) -> float:
        if self.network == "ring":
            return math.inf  # round and round
        return self.destination_m if self.destination_m is not None else self.length_m - 50.0


class SimulationConfig(Section):
    step_s: float = Field(0.05, gt=0, le=1, description="SUMO step: 20 Hz in the paper")
    policy_period_s: float = Field(1.0, gt=0, description="one meta-action per period: 1 Hz")
    episode_s: float = Field(100.0, gt=0, description="truncation time")
    lane_change_duration_s: float = Field(
        1.0, gt=0, le=5, description="SUMO --lanechange.duration: a lane change moves sideways over this time"
    )

    @model_validator(mode="after")
    def _whole_steps(self) -> "SimulationConfig":
        for name in ("policy_period_s", "episode_s"):
            ratio = getattr(self, name) / self.step_s
            if abs(ratio - round(ratio)) > 1e-6:
                raise ValueError(f"{name} ({getattr(self, name)}) must be a whole number of step_s ({self.step_s})")
        ratio = self.episode_s / self.policy_period_s
        if abs(ratio - round(ratio)) > 1e-6:
            raise ValueError(f"episode_s must be a whole number of policy_period_s ({self.policy_period_s})")
        return self

    @property
    def steps_per_action(self) -> int:
        return round(self.policy_period_s / self.step_s)

    @property
    def max_policy_steps(self) -> int:
        return round(self.episode_s / self.policy_period_s)


class VehicleConfig(Section):
    length_m: float = Field(5.0, gt=0)
    width_m: float = Field(2.0, gt=0)


class IdmConfig(Section):
    """IDM, eq. (1)-(2). Mapped onto SUMO's carFollowModel="IDM" attributes (see sim/sumo_files.py).

    SUMO's ``minGap`` is a bumper-to-bumper distance. The paper's d0 = 10 m comes from highway-env,
    where DISTANCE_WANTED = 10 m is measured centre to centre of 5 m cars, i.e. 5 m bumper to bumper;
    ``d0_centre_to_centre: true`` applies that reading (minGap = d0 - vehicle length).
    """

    a_max: float = Field(6.0, gt=0, description="maximum acceleration, m/s2 (SUMO accel)")
    b: float = Field(5.0, gt=0, description="comfortable deceleration, m/s2 (SUMO decel)")
    emergency_decel: float = Field(9.0, gt=0, description="SUMO emergencyDecel: the hardest braking allowed")
    time_headway_s: float = Field(1.5, gt=0, description="T (SUMO tau)")
    d0_m: float = Field(10.0, ge=0, description="minimum distance d0")
    d0_centre_to_centre: Bool = True
    delta: float = Field(4.0, gt=0, description="acceleration exponent (SUMO delta)")

    @model_validator(mode="after")
    def _decels(self) -> "IdmConfig":
        if self.emergency_decel < self.b:
            raise ValueError("emergency_decel must be at least b")
        return self


class MobilConfig(Section):
    """MOBIL, eq. (3)-(4), decided in our code; ``lc2013`` hands lane changing to SUMO instead."""

    model: Literal["mobil", "lc2013"] = "mobil"
    politeness: float = Field(0.001, ge=0, le=1, description="z")
    b_safe: float = Field(2.0, gt=0, description="maximum braking imposed on the new follower, m/s2")
    a_threshold: float = Field(0.2, ge=0, description="a_th, m/s2")
    decision_period_s: float = Field(1.0, gt=0, description="LANE_CHANGE_DELAY: one decision per vehicle per period")
    decision_slots: Int = Field(
        4, ge=1, description="vehicles decide in this many staggered groups per period (fewer = faster)"
    )
    b_safe_mandatory: float = Field(
        4.0, gt=0, description="networks, the reference ego: the braking a strategic change may impose on its new "
        "follower and on itself (MOBIL's safety criterion for a mandatory change; Kesting et al. 2007: 4 m/s2)"
    )
    strategic_lookahead_m: float = Field(
        300.0, gt=0, description="networks, the reference ego: within this distance (per lane change needed) of the "
        "end of a lane that does not lead along its route it changes toward one that does, where the safety "
        "criterion allows (the traffic's own strategic changes are SUMO's LC2013)"
    )
    gap_seeking_decel_mps2: float = Field(
        1.0, ge=0, description="networks, the reference ego: while a strategic change is not safe yet it brakes at "
        "least this hard, to drop back from the car alongside"
    )


class SpeedChange(Section):
    """A scripted actor's speed change: from ``at_s`` it moves toward ``speed_mps`` at ``rate_mps2``."""

    at_s: float = Field(ge=0, description="seconds after the start of the episode")
    speed_mps: float = Field(ge=0, description="the speed it moves to and then holds")
    rate_mps2: float = Field(gt=0, description="how fast it gets there (braking or accelerating), m/s2")


class LaneChangeEvent(Section):
    """A scripted actor's lane change: at ``at_s`` it moves to ``lane`` over ``duration_s``, checking
    nobody (as the ego's own lane changes: lane-change mode 0)."""

    at_s: float = Field(ge=0, description="seconds after the start of the episode")
    lane: Int = Field(ge=0, description="SUMO lane index it moves to (an adjacent lane)")
    duration_s: float = Field(1.0, gt=0, le=10, description="the lateral movement takes this long")


class ActorConfig(Section):
    """One vehicle of a scripted scenario (``traffic.source: scripted``), placed relative to the ego.

    ``driver: scripted`` drives its speed profile and lane changes and reacts to nobody (SUMO's
    safety off, as a test target on a track); ``driver: idm`` is SUMO's IDM with ``desired_speed_mps``
    as v0, which brakes for whoever is ahead of it (a vehicle the ego may cut in front of)."""

    id: str = Field(pattern=r"^[A-Za-z][A-Za-z0-9_]*$", description="its SUMO id (not 'ego')")
    lane: Int = Field(ge=0, description="SUMO lane index at the start")
    position_m: float = Field(description="its front bumper's distance ahead of the ego's front bumper at "
                              "the start (negative: behind)")
    speed_mps: float = Field(ge=0, description="speed at the start")
    driver: Literal["scripted", "idm"] = "scripted"
    desired_speed_mps: float | None = Field(None, gt=0, description="driver idm: IDM's v0 (null: its start speed)")
    speed_changes: tuple[SpeedChange, ...] = Field((), description="driver scripted: speed changes, in time order")
    lane_changes: tuple[LaneChangeEvent, ...] = Field((), description="lane changes, in time order")

    @model_validator(mode="after")
    def _script(self) -> "ActorConfig":
        if self.id == "ego":
            raise ValueError("an actor cannot be called 'ego'")
        for name in ("speed_changes", "lane_changes"):
            times = [e.at_s for e in getattr(self, name)]
            if times != sorted(times):
                raise ValueError(f"{self.id}: {name} must be in time order")
        if self.driver == "idm" and self.speed_changes:
            raise ValueError(f"{self.id}: speed_changes script a scripted actor; an idm actor drives by IDM")
        return self


class FlowConfig(Section):
    """A stream of cars SUMO inserts on a network (``traffic.source: flows``), at random (exponential)
    headways, driven by SUMO's IDM and its LC2013 lane changes."""

    route: tuple[str, ...] = Field(min_length=1, description="edge ids in driving order")
    vehicles_per_hour: float = Field(gt=0, le=10000)
    depart_lane: str = Field("best", pattern=r"^(best|random|free|allowed|first|[0-9]+)$",
                             description="SUMO departLane: best, random, free, allowed, first or a lane index")


class TrafficConfig(Section):
    """Where the surrounding cars start (see sim/traffic_plan.py) and how they drive.

    ``placement: highway_env`` (the paper default) places ``vehicles`` cars one after another, each
    ahead of the last one placed, in a random lane, as highway-env's ``Vehicle.create_random`` does
    for ``HighwayEnv._create_vehicles``: offset = (spacing_base_m + spacing_per_speed_s * v)
    * exp(-5/40 * lanes) / density * U(spacing_jitter). ``placement: per_lane`` fills every lane from
    the ego's front with ``vehicles_per_lane`` cars at random bumper gaps (``first_gap_m``, ``gap_m``).
    """

    source: Literal["idm_mobil", "fcd", "scripted", "flows", "ring", "platoon"] = Field(
        "idm_mobil", description="idm_mobil: reactive IDM + MOBIL traffic; fcd: replay the cars of replay_fcd "
        "exactly (non-reactive log replay); scripted: the vehicles of actors, placed around the ego and "
        "driven by their scripts (a critical scenario, see highway_sumo.env.scenarios); flows: a network's "
        "streams of cars (flows, routes_file), inserted by SUMO, changing lanes by SUMO's LC2013; ring: the "
        "ring road's cars (road.network ring), `vehicles` of them evenly spaced with the ego, driven by IDM "
        "with accel_noise_mps2 (sim/ring_traffic.py); platoon: `vehicles` cars in the ego's lane ahead of it, "
        "first_gap_m then gap_m apart, all at one initial_speed_mps draw, never changing lanes (sim/platoon_traffic.py)"
    )
    flows: tuple[FlowConfig, ...] = Field((), description="source flows: the streams of cars")
    routes_file: str | None = Field(None, description="source flows: a SUMO .rou.xml of your own (flows, "
                                    "vehicles, routes; vType 'traffic' is ours: IDM with idm's parameters)")
    warmup_s: float = Field(60.0, ge=0, description="source flows: the traffic runs this long before the ego "
                            "enters, so that the road is filled; source ring: every car, the ego too, drives as the "
                            "traffic does this long before the episode begins, so that its waves have formed")
    accel_noise_mps2: float = Field(0.0, ge=0, description="source ring: each car's IDM acceleration gets Gaussian "
                                    "noise of this spread times sqrt(simulation.step_s) at every step (Flow's "
                                    "accel_noise): what sets a ring's stop-and-go waves off")
    controlled_vehicles: Int = Field(0, ge=0, description="source ring, mixed autonomy: how many of the traffic's "
                                     "cars, spread evenly round the ring, are driven as the ego is (its meta-actions' "
                                     "target speeds, its lower level and its ACC, ego.longitudinal_safety) after the "
                                     "warm-up, besides the ego; the others stay human. highway_sumo.parallel_env gives "
                                     "each an agent of its own; the single-agent env holds their target speeds")
    controlled_share: float = Field(0.0, ge=0, lt=1, description="source flows, mixed autonomy on a network: the "
                                    "share of the cars of the flows on the ego's route (road.ego_route) that one "
                                    "shared policy drives, spread evenly in the order they enter "
                                    "(env/controlled_share.py): their target speeds by the meta-actions, their lane "
                                    "changes LC2013's; the others stay human")
    actors: tuple[ActorConfig, ...] = Field((), description="source scripted: the vehicles and their scripts")
    replay_fcd: str | None = Field(None, description="with source fcd: the recorded FCD file")
    placement: Literal["highway_env", "per_lane"] = Field(
        "highway_env", description="highway_env: one car after another in random lanes (the paper's simulator); "
        "per_lane: each lane filled from the ego's front at random gaps"
    )
    vehicles: Int = Field(30, ge=0, le=600, description="surrounding cars in all (placement highway_env)")
    density: float = Field(1.0, gt=0, description="highway-env vehicles_density: offsets are divided by it")
    spacing_base_m: float = Field(12.0, ge=0, description="highway-env default_spacing = 12 + 1.0 * v")
    spacing_per_speed_s: float = Field(1.0, ge=0, description="highway-env default_spacing = 12 + 1.0 * v")
    spacing_jitter: tuple[float, float] = Field(
        (0.9, 1.1), description="each offset is multiplied by U(lo, hi) (highway-env: uniform(0.9, 1.1))"
    )
    safe_start: Bool = Field(
        True, description="placement highway_env: move a car forward where its follower in that lane (the ego "
        "included) would brake harder than idm.b at t = 0 (highway-env has no such check: its starts brake at "
        "ACC_MAX)"
    )
    vehicles_per_lane: Int | None = Field(
        None, ge=0, le=200, description="M, placement per_lane only: 3M surrounding cars in all"
    )
    initial_speed_mps: tuple[float, float] = (20.0, 23.0)
    desired_speed_mps: tuple[float, float] | None = Field(
        None, description="IDM v0 drawn per vehicle; null = each keeps its initial speed (as highway-env)"
    )
    start_at_desired_speed: Bool = Field(
        False, description="with desired_speed_mps: each car starts at its own desired speed (its offset still "
        "from the initial_speed_mps draw), instead of braking from a faster start (IDM's free-road term brakes "
        "hard above v0)"
    )
    first_gap_m: tuple[float, float] = Field(
        (20.0, 50.0), description="placement per_lane: bumper gap from the ego's front to the first car of each lane; "
        "source platoon: to its last car"
    )
    gap_m: tuple[float, float] = Field(
        (20.0, 50.0), description="placement per_lane and source platoon: bumper gap between consecutive cars of a lane"
    )

    @model_validator(mode="after")
    def _ranges(self) -> "TrafficConfig":
        if self.controlled_vehicles and self.source != "ring":
            raise ValueError("controlled_vehicles belongs to source ring (mixed autonomy on the ring road)")
        if self.controlled_share and self.source != "flows":
            raise ValueError("controlled_share belongs to source flows (mixed autonomy on a network; the ring's is "
                             "controlled_vehicles)")
        if self.controlled_vehicles > self.vehicles:
            raise ValueError(f"controlled_vehicles {self.controlled_vehicles} exceeds vehicles {self.vehicles}")
        if self.accel_noise_mps2 and self.source != "ring":
            raise ValueError("accel_noise_mps2 belongs to source ring (SUMO's IDM drives the other sources' cars)")
        if self.source == "fcd" and not self.replay_fcd:
            raise ValueError("replay_fcd must name an FCD file when source is fcd")
        if self.actors and self.source != "scripted":
            raise ValueError("actors belong to source scripted")
        if (self.flows or self.routes_file) and self.source != "flows":
            raise ValueError("flows and routes_file belong to source flows")
        if self.source == "flows" and not (self.flows or self.routes_file):
            raise ValueError("source flows needs flows or a routes_file (see configs/env/merge.yaml)")
        ids = [a.id for a in self.actors]
        if len(set(ids)) != len(ids):
            raise ValueError("actors: two actors have the same id")
        if self.placement == "per_lane" and self.vehicles_per_lane is None:
            raise ValueError("placement per_lane needs vehicles_per_lane")
        if self.placement == "highway_env" and self.vehicles_per_lane is not None:
            raise ValueError("vehicles_per_lane applies to placement per_lane; with placement highway_env "
                             "set vehicles (the number of cars in all)")
        for name in ("initial_speed_mps", "desired_speed_mps", "first_gap_m", "gap_m", "spacing_jitter"):
            value = getattr(self, name)
            if value is not None:
                _range_ok(value, name)
                if value[0] < 0:
                    raise ValueError(f"{name} must not be negative")
        return self

    def placement_offset_m(self, speed: float, lanes: int) -> float:
        """placement highway_env: the front-to-front offset of a car at ``speed`` from the car placed
        before it, before the spacing_jitter draw (sim/traffic_plan.py)."""
        return (self.spacing_base_m + self.spacing_per_speed_s * speed) * (math.exp(-5.0 / 40.0 * lanes) / self.density)


class EgoConfig(Section):
    driver: Literal["agent", "reference", "competent", "follower_stopper", "human"] = Field(
        "agent", description="agent: meta-actions drive the ego; reference: IDM + MOBIL drive it (actions ignored); "
        "competent: a careful and competent human driver in the spirit of UN R157 (competent_driver; actions "
        "ignored); follower_stopper: Stern et al.'s wave-damping rule (follower_stopper; one lane; actions "
        "ignored); human: the ring's: the ego drives as its traffic does, IDM with its noise (actions ignored)"
    )
    initial_speed_mps: tuple[float, float] = (23.0, 25.0)
    max_speed_mps: float = Field(40.0, gt=0)
    start_lane: Int | None = Field(None, ge=0, description="SUMO lane index (on a network: of the first edge of "
                                   "its route); null = the middle lane")
    start_position_m: float = Field(50.0, ge=0, description="its back's distance from the start of the road (of "
                                    "its route's first edge)")
    start_clearance_m: float = Field(40.0, ge=0, description="networks: cars nearer than this to the ego's start in "
                                     "its lane are taken off the road before it enters")
    preferred_lane: Int = Field(0, ge=0, description="SUMO lane index where L = 1 (0 = rightmost)")
    target_speeds_mps: tuple[float, ...] = Field(
        (10.0, 15.0, 20.0, 25.0, 30.0, 35.0, 40.0), description="FASTER/SLOWER step along this grid"
    )
    speed_time_constant_s: float = Field(0.6, gt=0, description="1 / Kp of eq. (5) (highway-env KP_A = 1/0.6)")
    accel_limit: float = Field(5.0, gt=0, description="|a| bound of eq. (21), m/s2: the comfort bound of the "
                               "meta-actions' P control of speed")
    max_braking_mps2: float = Field(
        9.0, gt=0, description="the car's physical braking limit (emergency braking), m/s2, apart from the comfort "
        "bound accel_limit: what the lower level's safety functions (longitudinal_safety), the reference model's "
        "IDM and the competent driver may brake at (SUMO's emergencyDecel of the traffic is idm.emergency_decel)"
    )
    lane_change_safety: Literal["none", "mobil", "mobil_and_ego", "mobil_and_rss"] = Field(
        "none", description="none: the paper's ego starts any lane change it is told to; mobil: the lower level "
        "refuses (runs as IDLE, and the action mask forbids) a lane change that MOBIL's safety criterion (3) refuses "
        "the traffic, as the reference model's ego does; mobil_and_ego: also one after which the ego itself would "
        "brake harder than mobil.b_safe behind its new leader (IDM; no cutting in close behind a slower car); "
        "mobil_and_rss: the safety layer's (safety_layer): the new follower would brake no harder than "
        "safety_layer.follower_braking_mps2 (MOBIL's criterion 3 with R157's 3 m/s2), and RSS's safe distance "
        "holds both to the new leader and for the new follower. Beyond the paper"
    )
    lane_change_interval_s: float = Field(
        0.0, ge=0, description="no lane change starts within this long of the last one began (the mask forbids it; "
        "0: none). Beyond the paper: weaving is not driving"
    )
    longitudinal_safety: Literal["none", "idm", "rss"] = Field(
        "none", description="none: the paper's P control of speed alone; idm: the lower level accelerates no harder "
        "than IDM (v0 = max_speed_mps) would behind the leaders of the lanes the ego occupies, so the meta-action "
        "sets a speed the ego drives when the road allows (an ACC; beyond the paper); rss: at every simulation "
        "step the ego drives no faster than RSS's safe speed behind those leaders (safety_layer), braking up to "
        "max_braking_mps2 when a leader brakes or cuts in (the safety layer; beyond the paper)"
    )

    @property
    def speed_gain(self) -> float:
        return 1.0 / self.speed_time_constant_s

    @model_validator(mode="after")
    def _speeds(self) -> "EgoConfig":
        _range_ok(self.initial_speed_mps, "initial_speed_mps")
        grid = self.target_speeds_mps
        if len(grid) < 1 or list(grid) != sorted(set(grid)):
            raise ValueError("target_speeds_mps must be strictly increasing and not empty")
        if grid[0] < 0 or grid[-1] > self.max_speed_mps:
            raise ValueError("target_speeds_mps must lie in [0, max_speed_mps]")
        if self.initial_speed_mps[1] > self.max_speed_mps:
            raise ValueError("initial_speed_mps exceeds max_speed_mps")
        if self.max_braking_mps2 < self.accel_limit:
            raise ValueError(f"max_braking_mps2 {self.max_braking_mps2:g} is below accel_limit {self.accel_limit:g}: "
                             "the physical braking limit cannot be softer than the comfort bound")
        return self


class CompetentDriverConfig(Section):
    """The careful and competent human driver of UN Regulation 157 (Annex 4, Appendix 3), as the ego
    (``ego.driver: competent``; sim/ego_driver.py). It keeps its lane. It cruises at its start speed,
    following the car ahead by IDM with gentle braking (``cruise_*``), and reacts to a hazard as R157's
    model does: a cut-in is perceived once the other car has moved ``wandering_threshold_m`` +
    ``cut_in_perception_m`` sideways from its lane's centre toward the ego's lane; a leader braking
    harder than ``hazard_decel_mps2``, a leader moving out of the lane (the car it revealed), or a
    time to collision under ``hazard_ttc_s`` after ``perception_time_s``. Then, ``reaction_time_s``
    later (the foot off the accelerator meanwhile: ``release_decel_mps2``), it brakes with a jerk of
    ``jerk_mps3`` up to ``max_decel_mps2`` while it still closes in. Defaults: R157's and the JRC's
    models. Where it collides, no driver that brakes in its lane avoids the collision."""

    perception_time_s: float = Field(0.4, ge=0, description="R157: risk perception time (leader braking, cut-out, "
                                     "closing in)")
    reaction_time_s: float = Field(0.75, ge=0, description="R157: from perception to braking")
    max_decel_mps2: float = Field(7.59, gt=0, description="R157: its hardest braking, 0.774 g (at most "
                                  "ego.max_braking_mps2)")
    jerk_mps3: float = Field(12.65, gt=0, description="R157: how fast its braking builds up (0.774 g in 0.6 s)")
    release_decel_mps2: float = Field(0.4, ge=0, description="R157 (JRC): its deceleration during the reaction "
                                      "time, the foot off the accelerator")
    wandering_threshold_m: float = Field(0.375, ge=0, description="R157: lateral movement within a lane that is "
                                         "not yet a lane change")
    cut_in_perception_m: float = Field(0.72, ge=0, description="R157: lateral movement beyond the wandering "
                                       "threshold after which a cut-in is perceived")
    hazard_ttc_s: float = Field(4.0, gt=0, description="closing in on the car ahead with a time to collision "
                                "under this is a hazard (a stopped or slow car the cruise does not slow for)")
    hazard_decel_mps2: float = Field(5.0, gt=0, description="a leader braking harder than this is a hazard "
                                     "(R157, esmini: 5 m/s2)")
    cut_in_reaction_ttc_s: float | None = Field(
        None, gt=0, description="a perceived cut-in is a hazard only while the time to collision with the cutter "
        "is under this (esmini's ALKS reference driver: 2 s); null: every perceived cut-in (R157's model as "
        "written; docs/scenarios.md gives the verdicts' sensitivity to it)")
    cruise_time_headway_s: float = Field(2.0, gt=0, description="the time gap it keeps while cruising (IDM's T; "
                                         "a careful two-second gap)")
    cruise_min_gap_m: float = Field(2.0, ge=0, description="the bumper gap it keeps at a standstill (IDM's s0)")
    cruise_accel_mps2: float = Field(2.0, gt=0, description="its acceleration while cruising (IDM's a)")
    cruise_decel_mps2: float = Field(2.0, gt=0, description="its braking while cruising, before any hazard is "
                                     "perceived (IDM's b and the bound of its braking)")

    @property
    def delay_s(self) -> float:
        return self.perception_time_s + self.reaction_time_s


class FollowerStopperConfig(Section):
    """The FollowerStopper of Stern et al. (2018), the rule that damped a ring's waves in their field
    experiment (``ego.driver: follower_stopper``; sim/ego_driver.py): a commanded speed from the bumper gap
    and the leader's speed, tracked by the lower level. Beyond a gap of dx3 it drives ``desired_speed_mps``;
    below dx1 it stops; in between it blends toward min(leader's speed, desired speed). Each dx_k is
    ``dx0_m[k] + dv**2 / (2 * decel_mps2[k])``, dv the speed the ego closes in on its leader with. The gaps'
    and decelerations' defaults are the paper's."""

    desired_speed_mps: float = Field(4.5, gt=0, description="U: the speed it drives with room enough ahead, set "
                                     "by hand below the ring's uniform-flow speed as in the experiment (the paper "
                                     "gives no default; configs/env/ring.yaml's was tuned on validation seeds)")
    dx0_m: tuple[float, float, float] = Field((4.5, 5.25, 6.0), description="the three gaps at no closing speed")
    decel_mps2: tuple[float, float, float] = Field((1.5, 1.0, 0.5), description="the three decelerations that "
                                                   "widen them with the closing speed")

    @model_validator(mode="after")
    def _increasing(self) -> "FollowerStopperConfig":
        if not self.dx0_m[0] < self.dx0_m[1] < self.dx0_m[2]:
            raise ValueError("dx0_m must be increasing: the stop, blend and free gaps")
        if min(self.decel_mps2) <= 0 or not self.decel_mps2[0] >= self.decel_mps2[1] >= self.decel_mps2[2]:
            raise ValueError("decel_mps2 must be positive and not increasing, so that the gaps stay in order")
        return self


class ReferenceDriverConfig(Section):
    """The reference model's own parameters for the ego (``ego.driver: reference``), apart from the
    traffic's: null keeps the traffic's (``idm``, ``mobil``; the paper's reference), a value replaces it.
    The tuned reference (``--policy tuned_reference``, configs/policies/tuned_reference.yaml) sets them."""

    desired_speed_mps: float | None = Field(None, gt=0, description="IDM's v0 for the ego (null: "
                                            "ego.max_speed_mps)")
    a_max: float | None = Field(None, gt=0, description="IDM's acceleration a, m/s2")
    b: float | None = Field(None, gt=0, description="IDM's comfortable deceleration b, m/s2")
    time_headway_s: float | None = Field(None, gt=0, description="IDM's T")
    min_gap_m: float | None = Field(None, ge=0, description="IDM's s0, bumper to bumper")
    politeness: float | None = Field(None, ge=0, le=1, description="MOBIL's z")
    a_threshold: float | None = Field(None, ge=0, description="MOBIL's a_th, m/s2")
    b_safe: float | None = Field(None, gt=0, description="MOBIL's safe braking imposed on the new follower, m/s2")

    @property
    def changes_idm(self) -> bool:
        return any(v is not None for v in (self.a_max, self.b, self.time_headway_s, self.min_gap_m))


class SafetyLayerConfig(Section):
    """The safety layer of the lower level (``ego.longitudinal_safety: rss``, ``ego.lane_change_safety:
    mobil_and_rss``; sim/rss.py): RSS's safe longitudinal distance with UN R157's numbers, and R157's
    bound on the braking a lane change may force on the new follower."""

    response_time_s: float = Field(0.75, ge=0, description="RSS's response time rho (R157's reaction time)")
    ego_braking_mps2: float = Field(7.59, gt=0, description="the braking a rear car commits to in RSS's distance "
                                    "(R157: 0.774 g)")
    other_braking_mps2: float = Field(9.0, gt=0, description="the hardest a front car may brake (SUMO's "
                                      "emergencyDecel of the traffic)")
    min_gap_m: float = Field(2.0, ge=0, description="the bumper gap kept at a standstill")
    follower_braking_mps2: float = Field(3.0, gt=0, description="a lane change may not make the new follower "
                                         "brake harder than this by IDM (R157 5.2.5: 3 m/s2)")
    cut_in_caution: Bool = Field(False, description="the ego never closes on a slower car ahead in the next lane "
                                 "faster than it could shed, braking at ego_braking_mps2, before reaching it: a cut-in "
                                 "of that car stays avoidable")
    cut_in_speed_advantage_mps: float | None = Field(
        None, ge=0, description="with cut_in_caution: the ego may always be this much faster than the slower car "
        "ahead in the next lane, so that it can still overtake it (null: the caution's bound alone, which falls "
        "to that car's speed as the ego comes alongside)")


class SafetyMetricsConfig(Section):
    """How the safety measures of a critical scenario are taken (sim/safety.py; with measure_safety)."""

    forced_braking_window_s: float = Field(3.0, gt=0, description="after an ego lane change starts, the braking "
                                           "of its new follower counts as forced by the ego for this long")
    fault_window_s: float = Field(3.0, gt=0, description="a lane change started this long before a collision "
                                  "makes the one who changed lane the one at fault")
    jerk_window_s: float = Field(0.5, gt=0, description="the ego's jerk is the change of its acceleration over this "
                                 "span, divided by it (a step's change would measure the controller's steps)")


ObservationFeature = Literal["presence", "x", "y", "vx", "vy", "gap", "closing_rate", "lane_end"]
GridFeature = Literal["presence", "vx", "vy", "on_road"]


MAX_GRID_CELLS = 100_000  # an occupancy grid of more cells than this is a typo'd step, not an observation


class ObservationConfig(Section):
    """What the agent sees: ``type`` kinematics (rows: the ego, then its neighbours; env/observation.py),
    or highway-env's occupancy_grid or time_to_collision (env/grid_observations.py)."""

    type: Literal["kinematics", "occupancy_grid", "time_to_collision"] = Field(
        "kinematics", description="kinematics: a row per vehicle (layout, vehicles, features, the scales below); "
        "occupancy_grid: highway-env's OccupancyGrid, grid_features on a grid around the ego; "
        "time_to_collision: highway-env's TimeToCollision, speeds x lanes x horizon"
    )
    grid_features: tuple[GridFeature, ...] = Field(
        ("presence", "vx", "vy", "on_road"), description="occupancy_grid: the layers, highway-env's default"
    )
    grid_size_m: tuple[tuple[float, float], tuple[float, float]] = Field(
        ((-27.5, 27.5), (-27.5, 27.5)), description="occupancy_grid: [[back, front], [left, right]] of the grid "
        "around the ego, m (highway-env: along the road, then across it, positive to the right)"
    )
    grid_step_m: tuple[float, float] = Field((5.0, 5.0), description="occupancy_grid: a cell's length and width, m")
    grid_v_scale_mps: float = Field(
        80.0, gt=0, description="occupancy_grid: relative speeds are divided by this, then clipped to [-1, 1] "
        "(highway-env's range: twice its 40 m/s top speed)"
    )
    ttc_horizon_s: float = Field(10.0, gt=0, description="time_to_collision: how far ahead in time the grid looks")

    layout: Literal["nearest", "lanes"] = Field(
        "nearest", description="nearest: the N nearest by |dx|; lanes: leader and follower in each of the "
        "left, own and right lanes (N = 6 rows)"
    )
    vehicles: Int = Field(5, ge=0, le=60, description="N nearest surrounding vehicles observed (layout nearest)")
    features: tuple[ObservationFeature, ...] = ("presence", "x", "y", "vx", "vy")
    perception_m: float = Field(200.0, gt=0, description="vehicles farther than this are not seen")
    x_scale_m: float = Field(100.0, gt=0, description="relative x is divided by this, then clipped to [-1, 1]")
    v_scale_mps: float = Field(20.0, gt=0, description="relative speeds are divided by this, then clipped")
    gap_scale_m: float = Field(
        20.0, gt=0, description="feature gap: the bumper-to-bumper distance along the road (negative while the "
        "two overlap, side by side) divided by this, then clipped"
    )
    closing_rate_scale_s: float = Field(
        1.0, gt=0, description="feature closing_rate: the speed at which the bumper gap to the vehicle shrinks "
        "divided by the gap (1 / time to collision, 0 while it opens) times this, clipped to [0, 1]; 1 while the "
        "two overlap side by side"
    )
    lane_end_scale_m: float = Field(
        500.0, gt=0, description="feature lane_end (networks): how far ahead of the ego the lane of the row's vehicle "
        "goes on along the ego's route, divided by this and clipped to [0, 1] (1: as far as the scale or beyond; "
        "always 1 on the straight road)"
    )
    absolute_differences: Bool = Field(False, description="paper eq. (25)-(26): |dx| and |dv| instead of signed")

    @model_validator(mode="after")
    def _features(self) -> "ObservationConfig":
        for key in ("features", "grid_features"):
            values = getattr(self, key)
            if not values or len(set(values)) != len(values):
                raise ValueError(f"{key} must be a non-empty list without repeats")
        cells = 1
        for (low, high), step, axis in zip(self.grid_size_m, self.grid_step_m, ("along", "across")):
            if step <= 0 or high - low < step:
                raise ValueError(f"grid_size_m/grid_step_m: the grid {axis} the road ({low:g} to {high:g} m) must "
                                 f"hold at least one cell of {step:g} m (a step > 0)")
            cells *= math.ceil((high - low) / step)
        if self.type == "occupancy_grid" and cells > MAX_GRID_CELLS:
            raise ValueError(f"grid_size_m/grid_step_m make {cells:,} cells, more than {MAX_GRID_CELLS:,}: take a "
                             "coarser grid_step_m")
        default = ObservationConfig.model_fields
        if self.type == "occupancy_grid":  # keys of the kinematics rows that the grid would ignore in silence
            for key in ("features", "layout", "vehicles"):
                if getattr(self, key) != default[key].default:
                    raise ValueError(f"{key} belongs to type kinematics; with type occupancy_grid the grid's are "
                                     "grid_features, grid_size_m and grid_step_m")
        return self


class ActionConfig(Section):
    """How the agent drives the ego (env/acceleration_actions.py): highway-env's DiscreteMetaAction (meta, the
    paper's), ContinuousAction or DiscreteAction."""

    type: Literal["meta", "continuous", "discrete"] = Field(
        "meta", description="meta: the five meta-actions through the hierarchical controller; continuous: an "
        "acceleration (and with lateral a lane-change intent) in [-1, 1]; discrete: those quantised"
    )
    longitudinal: Bool = Field(True, description="continuous/discrete: an acceleration axis")
    lateral: Bool = Field(False, description="continuous/discrete: a lane-change axis: above 1/3 starts a change "
                          "to the left, below -1/3 to the right (SUMO's lane change, as the meta-actions)")
    acceleration_range_mps2: tuple[float, float] = Field(
        (-5.0, 5.0), description="continuous/discrete: the acceleration that -1 and 1 ask for (the ego's "
        "ego.accel_limit still bounds it)"
    )
    actions_per_axis: Int = Field(3, ge=2, le=21, description="discrete: values per axis, evenly from -1 to 1")

    @model_validator(mode="after")
    def _axes(self) -> "ActionConfig":
        if self.type != "meta" and not (self.longitudinal or self.lateral):
            raise ValueError("longitudinal and lateral are both false: the action would control nothing")
        if self.type == "meta":  # keys of the acceleration actions that the meta-actions would ignore in silence
            default = ActionConfig.model_fields
            for key in ("longitudinal", "lateral", "acceleration_range_mps2", "actions_per_axis"):
                if getattr(self, key) != default[key].default:
                    raise ValueError(f"{key} belongs to type continuous or discrete; the meta-actions (type meta) "
                                     "have none")
        low, high = self.acceleration_range_mps2
        if not low < high:
            raise ValueError("acceleration_range_mps2 must be [low, high] with low < high")
        return self


class RewardConfig(Section):
    """Eq. (27): r = -w_c*collision - w_v*(v - v_max)^2 - w_L*(L - 1)^2 (see env/reward.py)."""

    collision_weight: float = Field(1.0, ge=0)
    speed_weight: float = Field(0.1, ge=0)
    lane_weight: float = Field(0.4, ge=0)
    normalise: Bool = Field(True, description="map each step linearly to [0, 1]; false = raw eq. (27)")
    credit_remaining_on_arrival: Bool = Field(
        True, description="on arrival, credit the remaining steps at the arrival step's reward"
    )
    headway_weight: float = Field(
        0.0, ge=0, description="beyond eq. (27), a training lever: each step loses headway_weight * "
        "max(0, 1 - THW / headway_threshold_s), THW the time gap to the leader in the ego's lane; "
        "0 = the paper's reward. info['normalised_reward'] stays eq. (27) alone"
    )
    headway_threshold_s: float = Field(1.5, gt=0, description="time gap below which the headway terms act")
    follower_headway_weight: float = Field(
        0.0, ge=0, description="beyond eq. (27), a training lever: as headway_weight, for the time gap of "
        "the nearest follower in the ego's lane behind the ego (cutting in front of a close follower costs)"
    )
    lane_change_cost: float = Field(
        0.0, ge=0, description="beyond eq. (27), a training lever: subtracted in each step whose action "
        "starts a lane change"
    )
    unsafe_lane_change_cost: float = Field(
        0.0, ge=0, description="beyond eq. (27), a training lever: subtracted in each step whose action starts "
        "a lane change that MOBIL's safety criterion (3) would refuse, or after which the ego would brake harder "
        "than mobil.b_safe behind its new leader (a cost to learn from, not a rule: the lane change still happens)"
    )
    ttc_weight: float = Field(
        0.0, ge=0, description="beyond eq. (27), a training lever: each step loses ttc_weight * max(0, 1 - TTC / "
        "ttc_threshold_s), TTC the time to collision with the leader in the ego's lane at the step's end "
        "(inf while not closing in)"
    )
    ttc_threshold_s: float = Field(3.0, gt=0, description="time to collision below which the TTC term acts")
    forced_braking_weight: float = Field(
        0.0, ge=0, description="beyond eq. (27), a training lever: each m/s2 by which the braking the ego forces "
        "on a vehicle it moved in front of (sim/safety.py, as the scenario criterion measures it) exceeds "
        "forced_braking_threshold_mps2 costs this much, once, in the step where the episode's worst grows; "
        "measures safety during training"
    )
    forced_braking_threshold_mps2: float = Field(
        3.0, ge=0, description="forced braking above which the forced-braking term acts (UN R157 5.2.5: 3 m/s2)"
    )
    rear_braking_weight: float = Field(
        0.0, ge=0, description="beyond eq. (27), a training lever: each m/s2 by which the braking the ego asks of "
        "the vehicle behind it in its own lane (sim/safety.py's rear_braking_mps2, as the critical scenarios judge "
        "it) exceeds rear_braking_threshold_mps2 costs this much, once, in the step where the episode's worst "
        "grows; measures every safety measure at every simulation step of training (slower)"
    )
    rear_braking_threshold_mps2: float = Field(
        3.0, ge=0, description="rear braking above which the rear-braking term acts (the judge's bar: 3 m/s2)"
    )
    stranded_cost: float = Field(
        0.0, ge=0, description="beyond eq. (27), a training lever for the networks: subtracted, once, in the step "
        "where the ego is stranded at the end of a lane that does not lead along its route (the episode ends there "
        "as after a collision, but without collision_weight's cost)"
    )
    traffic_speed_weight: float = Field(
        0.0, ge=0, description="beyond eq. (27), a training lever for mixed autonomy: each step loses "
        "traffic_speed_weight * (1 - the mean speed of every car on the road / ego.max_speed_mps), so that the "
        "whole traffic's speed pays the ego (Flow's ring objective)"
    )


class SumoConfig(Section):
    """How SUMO runs; never what it simulates (the same seed gives the same episode either way)."""

    backend: Literal["libsumo", "traci"] = Field(
        "libsumo", description="libsumo: SUMO inside this process, fastest, one simulation per process "
        "(a second falls back to traci with a warning); traci: a SUMO program per environment, so several "
        "live in one process (SyncVectorEnv, DummyVecEnv, check_env, sumo-gui)"
    )
    ssm_output: str | None = Field(
        None, description="a file for SUMO's SSM device on the ego (its own TTC, DRAC and PET of every conflict, "
        "ssm_thresholds below): {episode} and {seed} name each episode's as for the FCD output; null: off"
    )
    ssm_thresholds: tuple[float, float, float] = Field(
        (3.0, 3.0, 2.0), description="SSM: a conflict is logged while TTC < a (s), DRAC > b (m/s2) or PET < c (s) "
        "(SUMO's defaults)"
    )
    fcd_emissions: bool = Field(
        False, description="the FCD output also gives every car's fuel and CO2 (mg/s) from SUMO's emissions device "
        "(its default HBEFA4 passenger car): the ring's and the merge's fuel per km (replay)"
    )

    @field_validator("ssm_output")
    @classmethod
    def _ssm_output(cls, value: str | None) -> str | None:
        if value is not None:
            try:
                value.format(episode=1, seed=0)
            except (KeyError, IndexError, ValueError) as err:
                raise ValueError(f"{value!r}: only {{episode}} and {{seed}} may be named in braces ({err!r})") from None
        return value


class EnvConfig(Section):
    sumo: SumoConfig = SumoConfig()
    road: RoadConfig = RoadConfig()
    simulation: SimulationConfig = SimulationConfig()
    vehicle: VehicleConfig = VehicleConfig()
    idm: IdmConfig = IdmConfig()
    mobil: MobilConfig = MobilConfig()
    traffic: TrafficConfig = TrafficConfig()
    ego: EgoConfig = EgoConfig()
    competent_driver: CompetentDriverConfig = CompetentDriverConfig()
    follower_stopper: FollowerStopperConfig = FollowerStopperConfig()
    reference_driver: ReferenceDriverConfig = ReferenceDriverConfig()
    safety_layer: SafetyLayerConfig = SafetyLayerConfig()
    safety_metrics: SafetyMetricsConfig = SafetyMetricsConfig()
    observation: ObservationConfig = ObservationConfig()
    action: ActionConfig = ActionConfig()
    reward: RewardConfig = RewardConfig()

    @model_validator(mode="after")
    def _cross_checks(self) -> "EnvConfig":
        lanes = self.road.lanes
        on_network = self.road.network not in ("straight", "ring")
        if (self.road.network == "ring") != (self.traffic.source == "ring"):
            raise ValueError("traffic.source ring and road.network ring go together (see configs/env/ring.yaml): "
                             f"here road.network is {self.road.network} and traffic.source {self.traffic.source}")
        if self.road.network == "ring" and (self.traffic.vehicles + 1) * self.vehicle.length_m >= self.road.length_m:
            raise ValueError(f"traffic.vehicles {self.traffic.vehicles} and the ego do not fit round a "
                             f"{self.road.length_m:g} m ring of {self.vehicle.length_m:g} m cars: lower traffic.vehicles "
                             "or lengthen road.length_m")
        if self.ego.driver == "human" and self.traffic.source != "ring":
            raise ValueError("ego.driver human drives as the ring's traffic does: it needs road.network ring")
        if self.traffic.controlled_vehicles and self.ego.longitudinal_safety == "rss":
            raise ValueError("traffic.controlled_vehicles drive with ego.longitudinal_safety none or idm (the ring's "
                             "controlled cars have no RSS layer)")
        if self.ego.driver == "follower_stopper" and lanes != 1:
            raise ValueError(f"ego.driver follower_stopper keeps to one lane: it needs road.lanes 1 (it is {lanes})")
        if on_network != (self.traffic.source == "flows"):
            raise ValueError("traffic.source flows and a road.network other than straight or ring go together: a "
                             "network's traffic comes from flows (the straight road's from idm_mobil, fcd or scripted); "
                             f"here road.network is {self.road.network} and traffic.source {self.traffic.source}")
        if self.road.network == "file" and self.road.lanes != RoadConfig.model_fields["lanes"].default:
            raise ValueError("road.lanes applies to the straight road and the built-in networks; a network file "
                             "(road.network: file) has its own lanes")
        if not on_network and self.ego.start_lane is not None and self.ego.start_lane >= lanes:
            raise ValueError(f"ego.start_lane {self.ego.start_lane} does not exist on a {lanes}-lane road")
        if self.ego.preferred_lane >= lanes:
            raise ValueError(f"ego.preferred_lane {self.ego.preferred_lane} does not exist on a {lanes}-lane road")
        if self.idm.d0_centre_to_centre and self.idm.d0_m < self.vehicle.length_m:
            raise ValueError("idm.d0_m measured centre to centre must be at least vehicle.length_m")
        if self.ego.max_speed_mps > self.road.speed_limit_mps:
            raise ValueError("ego.max_speed_mps exceeds road.speed_limit_mps")
        if self.observation.type == "time_to_collision" and \
                self.observation.ttc_horizon_s < self.simulation.policy_period_s:
            raise ValueError("observation.ttc_horizon_s is shorter than one policy period "
                             "(simulation.policy_period_s): the grid would have no time cell")
        speed = self.reference_driver.desired_speed_mps
        if speed is not None and speed > self.ego.max_speed_mps:
            raise ValueError(f"reference_driver.desired_speed_mps {speed:g} exceeds ego.max_speed_mps "
                             f"{self.ego.max_speed_mps:g}")
        if self.competent_driver.max_decel_mps2 > self.ego.max_braking_mps2:
            raise ValueError(f"competent_driver.max_decel_mps2 {self.competent_driver.max_decel_mps2:g} exceeds "
                             f"ego.max_braking_mps2 {self.ego.max_braking_mps2:g}, the car's braking limit")
        self._check_spacing()
        self._check_actors()
        return self

    def _check_spacing(self) -> None:
        """Without safe_start nothing moves a car placed too close: the smallest offset between two
        consecutive cars (sim/traffic_plan.py) must exceed a car's length, or cars start on top of each other."""
        t = self.traffic
        if t.source != "idm_mobil" or t.placement != "highway_env" or t.safe_start or t.vehicles == 0:
            return
        smallest = t.placement_offset_m(t.initial_speed_mps[0], self.road.lanes) * t.spacing_jitter[0]
        if smallest <= self.vehicle.length_m:
            raise ValueError(f"traffic: with safe_start false, two cars may start {smallest:.1f} m apart, front to "
                             f"front, less than a car's length ({self.vehicle.length_m:g} m): they would overlap; "
                             "raise traffic.spacing_base_m or lower traffic.density, or set safe_start true")

    def _check_actors(self) -> None:
        """Scripted actors must start on the road, apart from each other and the ego, and change
        lanes to adjacent lanes only."""
        lanes, length = self.road.lanes, self.vehicle.length_m
        ego_front = self.ego.start_position_m + length
        placed = [("the ego", self.ego_start_lane, 0.0)]
        for a in self.traffic.actors:
            front = ego_front + a.position_m
            if not length <= front <= self.road.length_m:
                raise ValueError(f"traffic.actors {a.id}: position_m {a.position_m:g} puts it off the road (its "
                                 f"front at {front:g} m of {self.road.length_m:g}; raise ego.start_position_m)")
            lane = a.lane
            if lane >= lanes:
                raise ValueError(f"traffic.actors {a.id}: lane {lane} does not exist on a {lanes}-lane road")
            for other, other_lane, other_pos in placed:
                if other_lane == lane and abs(other_pos - a.position_m) < length:
                    raise ValueError(f"traffic.actors {a.id} overlaps {other} at the start (lane {lane})")
            placed.append((a.id, lane, a.position_m))
            for change in a.lane_changes:
                if change.lane >= lanes or abs(change.lane - lane) != 1:
                    raise ValueError(f"traffic.actors {a.id}: a lane change from lane {lane} to {change.lane} is "
                                     "not to an adjacent lane of the road")
                lane = change.lane

    def to_yaml(self) -> str:
        """Every key as YAML, readable back by ``load_config`` (or ``config=`` of the env)."""
        return yaml.safe_dump(self.model_dump(mode="json"), sort_keys=False)

    @property
    def traffic_vehicles(self) -> int:
        """Surrounding cars of a planned episode, whatever the placement."""
        t = self.traffic
        return t.vehicles if t.placement == "highway_env" else int(t.vehicles_per_lane) * self.road.lanes

    @property
    def ego_start_lane(self) -> int:
        return self.ego.start_lane if self.ego.start_lane is not None else self.road.lanes // 2

    @property
    def min_gap_m(self) -> float:
        """SUMO minGap (bumper to bumper) from the paper's d0."""
        d0 = self.idm.d0_m
        return d0 - self.vehicle.length_m if self.idm.d0_centre_to_centre else d0

    def steps_of(self, seconds: float) -> int:
        """The simulation steps a span of ``seconds`` covers (a lane change's, rounded up)."""
        return math.ceil(seconds / self.simulation.step_s - 1e-9)


# What belongs to the agent rather than to the scenario: what it sees and how its actions act (the
# speed grid and the lower level's safety checks), and the reward shaping that only its training
# uses. Everything else of an EnvConfig is the scenario.


AGENT_VIEW_KEYS = ("observation", "action", "ego.target_speeds_mps", "ego.lane_change_safety",
                   "ego.longitudinal_safety", "ego.lane_change_interval_s", "safety_layer", "reference_driver")
RUNTIME_KEYS = ("sumo",)  # how SUMO runs, not what it simulates
TRAINING_ONLY_KEYS = ("reward.headway_weight", "reward.headway_threshold_s", "reward.follower_headway_weight",
                      "reward.lane_change_cost", "reward.unsafe_lane_change_cost", "reward.ttc_weight",
                      "reward.ttc_threshold_s", "reward.forced_braking_weight",
                      "reward.forced_braking_threshold_mps2", "reward.rear_braking_weight",
                      "reward.rear_braking_threshold_mps2", "reward.traffic_speed_weight", "reward.stranded_cost")


def _dig(data: dict, dotted: str) -> tuple[dict, str]:
    *path, leaf = dotted.split(".")
    for key in path:
        data = data[key]
    return data, leaf


def config_value(config: EnvConfig, dotted: str) -> Any:
    """The JSON value of a dotted key (``ego.target_speeds_mps``) of an env config."""
    parent, leaf = _dig(config.model_dump(mode="json"), dotted)
    return parent[leaf]


def with_agent_view(scenario: EnvConfig, trained_in: EnvConfig) -> EnvConfig:
    """``scenario`` with the observation and controller (AGENT_VIEW_KEYS) of a policy trained in ``trained_in``."""
    return make_config(scenario.model_dump(mode="json"),
                       **{key: config_value(trained_in, key) for key in AGENT_VIEW_KEYS})


def road_and_traffic_of(config: EnvConfig) -> dict[str, Any]:
    """The env config less the agent's and the runtime's keys: what two policies must share to be compared."""
    data = config.model_dump(mode="json")
    for dotted in (*AGENT_VIEW_KEYS, *TRAINING_ONLY_KEYS, *RUNTIME_KEYS):
        parent, leaf = _dig(data, dotted)
        parent.pop(leaf)
    return data


def make_config(data: Mapping[str, Any] | None = None, source: str = "overrides", **overrides: Any) -> EnvConfig:
    """Build an EnvConfig from a nested mapping plus keyword overrides (nested dicts or dotted keys)."""
    merged = _merge(dict(data or {}), overrides)
    try:
        return EnvConfig.model_validate(merged)
    except ValidationError as err:
        raise ConfigError(format_validation_error(err, source, EnvConfig)) from None


def load_config(path: str | Path | None = None, **overrides: Any) -> EnvConfig:
    """The env config from a YAML file or a shipped name (or the paper defaults) with overrides on top."""
    path = config_path(path, "env") if path is not None else None
    data = load_yaml(path) if path is not None else {}
    source = str(path) if path else "overrides"
    if overrides and path is not None:  # an error then names what brought the bad key: the file, or the overrides
        make_config(data, source=source)
        source = f"overrides of {path.name} ({', '.join(overrides)})"
    return make_config(data, source=source, **overrides)
