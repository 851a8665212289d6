"""Critical scenarios: logical scenarios (parameter ranges) that a seed turns into concrete ones.

A logical scenario (``configs/scenarios/NAME.yaml``) names a family, the ranges of its parameters,
its duration and its pass criteria. ``sample(scenario, k)`` draws the parameters of sample ``k``
from a stream of its own (the scenario's name and ``k``), so every sample replays exactly, and the
family's builder below turns them into env overrides: scripted actors around the ego (sim/
scripted_traffic.py), or, for ``mixed_speeds``, planned traffic whose drivers want different speeds.

The families follow UN R157 (ALKS: cut-in, cut-out, decelerating leader), Euro NCAP's car-to-car
rear tests (stationary and braking targets) and CARLA ScenarioRunner / CommonRoad (parameterised
scenarios with pass criteria). Positions are bumper gaps ahead of the ego (negative: behind) at the
start; the ego starts in the middle lane at ``EGO_START_M`` along the road, so actors fit behind it.
"""

from __future__ import annotations

import math
import re
import zlib
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Literal

import numpy as np
from pydantic import Field, ValidationError, model_validator

from highway_sumo.config import PACKAGED_CONFIGS, EnvConfig, Section, format_validation_error, load_yaml, make_config
from highway_sumo.errors import ConfigError
from highway_sumo.seeds import SCENARIO_RESET_SEED_BASE
from highway_sumo.sim.idm import Idm

EGO_START_M = 300.0  # the ego's start along the road: room for actors behind it
EGO_LANE = 1  # the middle lane of three, so that either side can be used
SCENARIO_DIR = PACKAGED_CONFIGS / "scenarios"

Family = Literal["decelerating_leader", "cut_in", "cut_out", "stopped_vehicle", "fast_approach", "queue_end",
                 "mixed_speeds"]


class Criteria(Section):
    """A sample passes when none of these is violated (a null threshold is reported, not judged).

    Three are judged against the calibrated competent driver (UN R157's, sim/ego_driver.py) on the same
    sample, so that what the sample forces on every driver fails nobody: progress, the braking asked of
    the car behind, and the rear time to collision."""

    collision: bool = Field(True, description="an ego collision fails the sample, whoever was at fault")
    min_ttc_s: float | None = Field(1.0, gt=0, description="the ego's time to collision with the vehicle ahead "
                                    "must stay at or above this")
    min_gap_m: float | None = Field(2.0, ge=0, description="the bumper gap to the vehicle ahead must stay at or "
                                    "above this")
    max_forced_braking_mps2: float | None = Field(3.0, gt=0, description="a vehicle the ego moved in front of "
                                                  "must not brake harder than this (R157 5.2.5: 3 m/s2)")
    max_ego_braking_mps2: float | None = Field(None, gt=0, description="the ego's hardest braking (null: reported "
                                               "only; ego.max_braking_mps2 bounds it)")
    min_progress_m: float | None = Field(None, ge=0, description="the ego must travel at least this far (an "
                                         "absolute bar; min_progress_ratio is the one that is fair to the sample)")
    min_progress_ratio: float | None = Field(
        0.9, ge=0, le=2, description="the ego must travel at least this share of the competent driver's distance "
        "on the same sample: stopping or crawling without cause fails, a queue that stops everyone fails nobody")
    max_rear_braking_mps2: float | None = Field(
        3.0, gt=0, description="the ego must not ask the car behind it in its lane to brake harder than this, or "
        "than the competent driver asked on the same sample (braking for a cause)")
    min_rear_ttc_s: float | None = Field(
        1.0, gt=0, description="the car behind must not close in on the ego with a time to collision under this, "
        "or under the competent driver's on the same sample")
    max_lane_changes: int | None = Field(None, ge=0, description="comfort: the most lane changes the ego may make "
                                         "in the sample (the shipped families: one every 10 s of their duration; "
                                         "null: reported only, as lane changes a minute)")
    max_jerk_mps3: float | None = Field(None, gt=0, description="comfort: the ego's hardest jerk "
                                        "(safety_metrics.jerk_window_s; null: reported only)")
    max_short_gap_share: float | None = Field(
        None, ge=0, le=1, description="UN R157 5.2.3.3: the share of the moving time the ego may follow closer than "
        "R157's minimum following distance without opening the gap (rollout/following_distance.py; null: reported "
        "only, as short_gap_share; the benchmark tasks' judge bounds it at 0.1)")


class LogicalScenario(Section):
    name: str
    family: Family
    description: str = ""
    duration_s: float = Field(20.0, gt=0)
    parameters: dict[str, Any] = Field(
        default_factory=dict, description="name -> [low, high] (uniform) or {choices: [...]} (one of them)")
    criteria: Criteria = Criteria()

    @model_validator(mode="after")
    def _parameters(self) -> "LogicalScenario":
        needed, optional = set(PARAMETERS[self.family]), set(OPTIONAL_PARAMETERS[self.family])
        given = set(self.parameters)
        if needed - given or given - needed - optional:
            extra = f" (optional: {sorted(optional)})" if optional else ""
            raise ValueError(f"family {self.family} takes the parameters {sorted(needed)}{extra}; missing "
                             f"{sorted(needed - given)}, unknown {sorted(given - needed - optional)}")
        for key, spec in self.parameters.items():
            if isinstance(spec, dict):
                if set(spec) != {"choices"} or not isinstance(spec["choices"], list) or not spec["choices"]:
                    raise ValueError(f"parameters.{key}: expected {{choices: [...]}} with at least one choice")
            elif not (isinstance(spec, list) and len(spec) == 2 and all(isinstance(x, (int, float))
                                                                         and not isinstance(x, bool)
                                                                         and math.isfinite(x) for x in spec)
                      and spec[0] <= spec[1]):
                raise ValueError(f"parameters.{key}: expected [low, high] finite numbers with low <= high, or "
                                 "{choices: [...]}")
            _check_domain(key, spec, self.duration_s)
        return self

    @model_validator(mode="after")
    def _name(self) -> "LogicalScenario":
        if not re.fullmatch(r"[A-Za-z0-9][A-Za-z0-9_.-]*", self.name) or ".." in self.name:
            raise ValueError(f"name {self.name!r}: letters, digits, '_', '-' and '.' only (it names files: no "
                             "folders, no '..')")
        return self


# What each parameter may be, so that no sample is vacuous (a stopped car behind the ego, a cut-in after
# the end): ("number", low, high), ("int", low, high), ("choice", values), ("bool",), ("time",): a moment
# before the sample's end.
DOMAINS: dict[str, tuple] = {
    "ego_speed_mps": ("number", 1.0, 40.0), "time_gap_s": ("number", 0.1, 10.0), "brake_at_s": ("time",),
    "deceleration_mps2": ("number", 0.1, 12.0), "final_speed_mps": ("number", 0.0, 40.0),
    "neighbours": ("int", 0, 2), "side": ("choice", ("left", "right")), "cut_in_gap_m": ("number", 0.0, 500.0),
    "speed_difference_mps": ("number", -20.0, 40.0), "start_s": ("time",),
    "lateral_duration_s": ("number", 0.1, 10.0), "leader_gap_m": ("number", 0.0, 500.0), "cut_out_at_s": ("time",),
    "obstacle_speed_mps": ("number", 0.0, 40.0), "obstacle_beyond_leader_m": ("number", 0.0, 1000.0),
    "distance_m": ("number", 0.0, 3000.0), "leader_slower_mps": ("number", 0.0, 40.0),
    "approacher_behind_m": ("number", 0.0, 250.0), "approach_faster_mps": ("number", 0.0, 40.0),
    "queue_distance_m": ("number", 0.0, 3000.0), "cars_per_lane": ("int", 1, 20),
    "queue_spacing_m": ("number", 0.0, 50.0), "restarts": ("bool",), "restart_at_s": ("time",),
    "restart_speed_mps": ("number", 0.0, 40.0), "density": ("number", 0.05, 10.0),
    "slowest_desired_mps": ("number", 1.0, 40.0), "fastest_desired_mps": ("number", 1.0, 40.0),
    "follower_time_gap_s": ("number", 0.5, 10.0),
}


def _check_domain(key: str, spec: Any, duration_s: float) -> None:
    values = spec["choices"] if isinstance(spec, dict) else spec
    kind, *bounds = DOMAINS[key]
    for value in values:
        if kind == "choice":
            if value not in bounds[0]:
                raise ValueError(f"parameters.{key}: {value!r} is not one of {', '.join(bounds[0])}")
            continue
        if kind == "bool":
            if not isinstance(value, bool):
                raise ValueError(f"parameters.{key}: {value!r} is not true or false")
            continue
        if key == "follower_time_gap_s" and value is None:
            continue  # no follower
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
            raise ValueError(f"parameters.{key}: {value!r} is not a number")
        if kind == "int" and isinstance(spec, dict) and value != int(value):
            raise ValueError(f"parameters.{key}: {value!r} is not a whole number")
        low, high = (0.0, duration_s) if kind == "time" else bounds
        if not low <= value <= high or (kind == "time" and value >= duration_s):
            what = f"before the sample's end (duration_s {duration_s:g})" if kind == "time" else f"in [{low:g}, {high:g}]"
            raise ValueError(f"parameters.{key}: {value!r} must be {what}")


@dataclass(frozen=True)
class ConcreteScenario:
    """One sample: the parameters drawn, and what the env needs to play it."""

    name: str
    family: str
    index: int
    parameters: dict[str, Any]
    overrides: dict[str, Any]  # env overrides: traffic, ego start, episode length
    criteria: Criteria

    @property
    def seed(self) -> int:
        """The env's reset seed (only SUMO's own seed and, for mixed_speeds, the traffic draw)."""
        return SCENARIO_RESET_SEED_BASE + self.index

    @property
    def label(self) -> str:
        return f"{self.name}_{self.index:04d}"


def _draw(rng: np.random.Generator, spec: Any) -> Any:
    if isinstance(spec, dict):
        choices = spec["choices"]
        return choices[int(rng.integers(len(choices)))]
    low, high = spec
    return float(rng.uniform(low, high))


def sample(scenario: LogicalScenario, index: int) -> ConcreteScenario:
    """Sample ``index`` of ``scenario``: parameters drawn in the order of the family's list, from a
    stream that depends on the scenario's name and the index only."""
    if index < 0:
        raise ConfigError(f"sample index {index}: must be >= 0")
    rng = np.random.default_rng([zlib.crc32(scenario.name.encode()), index])
    params = {key: _draw(rng, scenario.parameters[key]) for key in PARAMETERS[scenario.family]}
    # then the optional ones a file gives (after the others, so that a file without them draws as before)
    for key in OPTIONAL_PARAMETERS[scenario.family]:
        params[key] = _draw(rng, scenario.parameters[key]) if key in scenario.parameters else None
    overrides = BUILDERS[scenario.family](params)
    overrides.setdefault("simulation", {})["episode_s"] = scenario.duration_s
    return ConcreteScenario(scenario.name, scenario.family, index, params, overrides, scenario.criteria)


def scenario_config(base: EnvConfig, concrete: ConcreteScenario, **overrides: Any) -> EnvConfig:
    """``base`` (a policy's own env config: its observation and controller) playing ``concrete``."""
    data = base.model_dump(mode="json")
    data["traffic"] = EnvConfig().traffic.model_dump(mode="json")  # the scenario's traffic, not the base's
    return make_config(data, source=f"scenario {concrete.label}", **concrete.overrides, **overrides)


# ----------------------------------------------------------------------------------- loading
def scenario_names() -> list[str]:
    return sorted(p.stem for p in SCENARIO_DIR.glob("*.yaml"))


def load_scenario(name_or_path: str | Path) -> LogicalScenario:
    """A shipped scenario by name (``cut_in``) or a YAML path."""
    path = Path(name_or_path)
    if not path.exists() and path.suffix not in (".yaml", ".yml"):
        path = SCENARIO_DIR / f"{name_or_path}.yaml"
        if not path.exists():
            raise ConfigError(f"{name_or_path!r} is neither a scenario file nor a shipped scenario "
                              f"({', '.join(scenario_names())})")
    data = load_yaml(path)
    data.setdefault("name", path.stem)
    try:
        return LogicalScenario.model_validate(data)
    except ValidationError as err:
        raise ConfigError(format_validation_error(err, str(path))) from None


def load_scenarios(names: list[str] | None = None) -> list[LogicalScenario]:
    """The named scenarios, or every shipped one."""
    return [load_scenario(n) for n in (names or scenario_names())]


# ----------------------------------------------------------------------------------- families
def _actor(id: str, lane: int, gap: float, speed: float, length: float = 5.0, **script: Any) -> dict:
    """An actor whose rear bumper is ``gap`` ahead of the ego's front (negative: its front is -gap behind
    the ego's back)."""
    position = gap + length if gap >= 0 else gap - length
    return {"id": id, "lane": lane, "position_m": position, "speed_mps": speed, **script}


def _ego(speed: float) -> dict:
    return {"initial_speed_mps": [speed, speed], "start_position_m": EGO_START_M, "start_lane": EGO_LANE}


def _follower(p: dict, speed: float) -> list[dict]:
    """An IDM car behind the ego in its lane, ``follower_time_gap_s`` behind it at its speed (none where the
    parameter is not given): the traffic that a driver braking for nothing, or crawling, endangers. Its
    desired speed is the one at which IDM (the paper's parameters) holds that gap: it neither closes in nor
    drops back while the ego keeps its speed."""
    time_gap = p.get("follower_time_gap_s")
    if time_gap is None:
        return []
    idm = Idm(EnvConfig())
    gap = max(time_gap * speed, 1.05 * idm.desired_gap(speed, speed))
    # 1 - (v / v0)^delta = (s* / s)^2 at equilibrium
    desired = speed / (1.0 - (idm.desired_gap(speed, speed) / gap) ** 2) ** (1.0 / idm.delta)
    return [{"id": "follower", "lane": EGO_LANE, "position_m": -gap - 5.0, "speed_mps": speed, "driver": "idm",
             "desired_speed_mps": desired}]


def _neighbours(count: int, speed: float, offsets: tuple[float, ...] = (-12.0, 14.0)) -> list[dict]:
    """``count`` (0-2) IDM cars beside the ego, one per adjacent lane, so a lane change is not free."""
    lanes = (EGO_LANE + 1, EGO_LANE - 1)
    return [{"id": f"side{k}", "lane": lanes[k], "position_m": offsets[k], "speed_mps": speed, "driver": "idm"}
            for k in range(int(count))]


def _decelerating_leader(p: dict) -> dict:
    v = p["ego_speed_mps"]
    lead = _actor("leader", EGO_LANE, p["time_gap_s"] * v, v,
                  speed_changes=[{"at_s": p["brake_at_s"], "speed_mps": p["final_speed_mps"],
                                  "rate_mps2": p["deceleration_mps2"]}])
    return {"ego": _ego(v), "traffic": {"source": "scripted",
                                        "actors": [lead, *_neighbours(p["neighbours"], v), *_follower(p, v)]}}


def _cut_in(p: dict) -> dict:
    v = p["ego_speed_mps"]
    v_cut = max(0.0, v - p["speed_difference_mps"])
    lane = EGO_LANE + (1 if p["side"] == "left" else -1)
    # where it must start for its rear to be cut_in_gap_m ahead of the ego's front when it starts moving
    # over, the ego keeping its speed meanwhile
    gap0 = p["cut_in_gap_m"] + (v - v_cut) * p["start_s"]
    cutter = _actor("cutter", lane, gap0, v_cut, lane_changes=[{"at_s": p["start_s"], "lane": EGO_LANE,
                                                                "duration_s": p["lateral_duration_s"]}])
    return {"ego": _ego(v), "traffic": {"source": "scripted", "actors": [cutter, *_follower(p, v)]}}


def _cut_out(p: dict) -> dict:
    v = p["ego_speed_mps"]
    lane = EGO_LANE + (1 if p["side"] == "left" else -1)
    gap = p["leader_gap_m"]
    leader = _actor("leader", EGO_LANE, gap, v, lane_changes=[{"at_s": p["cut_out_at_s"], "lane": lane,
                                                               "duration_s": p["lateral_duration_s"]}])
    v_obstacle = p["obstacle_speed_mps"]
    # its rear is obstacle_beyond_leader_m ahead of the leader's front when the leader moves out
    beyond = gap + 5.0 + p["obstacle_beyond_leader_m"] + (v - v_obstacle) * p["cut_out_at_s"]
    obstacle = _actor("obstacle", EGO_LANE, beyond, v_obstacle)
    return {"ego": _ego(v), "traffic": {"source": "scripted", "actors": [leader, obstacle, *_follower(p, v)]}}


def _stopped_vehicle(p: dict) -> dict:
    v = p["ego_speed_mps"]
    stopped = _actor("stopped", EGO_LANE, p["distance_m"], 0.0)
    return {"ego": _ego(v), "traffic": {"source": "scripted",
                                        "actors": [stopped, *_neighbours(p["neighbours"], v), *_follower(p, v)]}}


def _fast_approach(p: dict) -> dict:
    v = p["ego_speed_mps"]
    lane = EGO_LANE + (1 if p["side"] == "left" else -1)
    slow = _actor("slow_leader", EGO_LANE, p["leader_gap_m"], max(0.0, v - p["leader_slower_mps"]))
    fast_speed = v + p["approach_faster_mps"]
    fast = _actor("approacher", lane, -p["approacher_behind_m"], fast_speed, driver="idm",
                  desired_speed_mps=fast_speed)
    return {"ego": _ego(v), "traffic": {"source": "scripted", "actors": [slow, fast, *_follower(p, v)]}}


def _queue_end(p: dict) -> dict:
    v = p["ego_speed_mps"]
    actors = []
    restart = bool(p["restarts"])
    for lane in range(3):
        for k in range(int(p["cars_per_lane"])):
            gap = p["queue_distance_m"] + lane * 3.0 + k * (5.0 + p["queue_spacing_m"])
            script = {"speed_changes": [{"at_s": p["restart_at_s"] + 0.5 * k, "speed_mps": p["restart_speed_mps"],
                                         "rate_mps2": 1.5}]} if restart else {}
            actors.append(_actor(f"queue{lane}_{k}", lane, gap, 0.0, **script))
    return {"ego": _ego(v), "traffic": {"source": "scripted", "actors": actors + _follower(p, v)}}


def _mixed_speeds(p: dict) -> dict:
    return {"ego": {"initial_speed_mps": [23.0, 25.0]},
            "traffic": {"desired_speed_mps": [p["slowest_desired_mps"], p["fastest_desired_mps"]],
                        "start_at_desired_speed": True, "density": p["density"]}}


BUILDERS: dict[str, Callable[[dict], dict]] = {
    "decelerating_leader": _decelerating_leader, "cut_in": _cut_in, "cut_out": _cut_out,
    "stopped_vehicle": _stopped_vehicle, "fast_approach": _fast_approach, "queue_end": _queue_end,
    "mixed_speeds": _mixed_speeds,
}
# Each family's parameters, in the order they are drawn.
PARAMETERS: dict[str, tuple[str, ...]] = {
    "decelerating_leader": ("ego_speed_mps", "time_gap_s", "brake_at_s", "deceleration_mps2", "final_speed_mps",
                            "neighbours"),
    "cut_in": ("ego_speed_mps", "side", "cut_in_gap_m", "speed_difference_mps", "start_s", "lateral_duration_s"),
    "cut_out": ("ego_speed_mps", "side", "leader_gap_m", "cut_out_at_s", "lateral_duration_s", "obstacle_speed_mps",
                "obstacle_beyond_leader_m"),
    "stopped_vehicle": ("ego_speed_mps", "distance_m", "neighbours"),
    "fast_approach": ("ego_speed_mps", "side", "leader_gap_m", "leader_slower_mps", "approacher_behind_m",
                      "approach_faster_mps"),
    "queue_end": ("ego_speed_mps", "queue_distance_m", "cars_per_lane", "queue_spacing_m", "restarts",
                  "restart_at_s", "restart_speed_mps"),
    "mixed_speeds": ("density", "slowest_desired_mps", "fastest_desired_mps"),
}
# Parameters a file may leave out (then None), drawn after the family's own in this order.
OPTIONAL_PARAMETERS: dict[str, tuple[str, ...]] = {
    family: ("follower_time_gap_s",) for family in PARAMETERS if family != "mixed_speeds"
} | {"mixed_speeds": ()}
