"""A benchmark task: one named file in ``configs/tasks/`` that says which road and traffic, how long an
episode is, which seeds are for development and which for a confirmatory look, what progress means on
that road, and what every episode is judged on (the random-traffic judge, rollout/episode_judge.py).

``highway-sumo benchmark --list`` lists the shipped ones; ``evaluate --task NAME`` and ``benchmark``
bring a task's road, traffic, seeds and judge. A task also holds its own baselines' parameters: the
reference model tuned on its development seeds (``tuned_reference``, by scripts/results/tune_reference.py
--task) and the frontier planner's search (``frontier``, agents/lookahead.py).
"""

from __future__ import annotations

import hashlib
from pathlib import Path
from typing import Any, Literal

from pydantic import Field, PrivateAttr, ValidationError, model_validator

from highway_sumo.config.env import AGENT_VIEW_KEYS, RUNTIME_KEYS, EnvConfig, config_value, load_config, make_config
from highway_sumo.config.loader import (
    PACKAGED_CONFIGS, Bool, Int, PositiveInt, Section, config_path, format_validation_error, load_yaml,
)
from highway_sumo.errors import ConfigError
from highway_sumo.seeds import CONFIRMATORY_SEED_BASE, CONFIRMATORY_SEEDS, TEST_SEED_BASE

TASKS_DIR = PACKAGED_CONFIGS / "tasks"
# What progress is on a road (higher is better): the distance driven in the episode's time, or, on a road with
# a destination, the mean speed of the ego's way there (its distance over the time it took; an episode that does
# not arrive is counted as standing still from where it ended until the episode's time is up).
PROGRESS_UNITS = {"distance": "m", "route_speed": "m/s"}


class TaskSeeds(Section):
    development_first: Int = Field(TEST_SEED_BASE, ge=TEST_SEED_BASE, lt=CONFIRMATORY_SEED_BASE,
                                   description="the first development seed (tune and choose on these)")
    development: PositiveInt = Field(50, description="development seeds: development_first + k")
    confirmatory_first: Int = Field(CONFIRMATORY_SEED_BASE, ge=CONFIRMATORY_SEED_BASE,
                                    description="the first confirmatory seed (one look for a frozen driver, in "
                                    "the ledger)")
    confirmatory: PositiveInt = Field(50, description="confirmatory seeds: confirmatory_first + k")

    @model_validator(mode="after")
    def _inside(self) -> "TaskSeeds":
        if self.development_first + self.development > CONFIRMATORY_SEED_BASE:
            raise ValueError("the development seeds run into the confirmatory range")
        if self.confirmatory_first + self.confirmatory > CONFIRMATORY_SEED_BASE + CONFIRMATORY_SEEDS:
            raise ValueError("the confirmatory seeds run past the confirmatory range")
        return self

    def development_seeds(self, count: int | None = None) -> list[int]:
        count = self.development if count is None else count
        if count > self.development:
            raise ConfigError(f"the task has {self.development} development seeds, not {count} (seeds.development)")
        return [self.development_first + k for k in range(count)]

    def confirmatory_seeds(self) -> list[int]:
        return [self.confirmatory_first + k for k in range(self.confirmatory)]


class JudgeConfig(Section):
    """The random-traffic judge's criteria, on the critical scenarios' terms and with their calibrated
    thresholds (env/scenarios.py's Criteria); a null threshold is reported, not judged. In random traffic there
    is no competent driver's run of the same sample, so the criteria on the traffic behind are absolute."""

    collision: Bool = Field(True, description="an ego collision fails the episode, whoever was at fault")
    stranding: Bool = Field(True, description="ending at a lane's end off the route (a merge or an exit missed) "
                            "fails the episode")
    min_ttc_s: float | None = Field(1.0, gt=0, description="the ego's time to collision with the car ahead")
    min_gap_m: float | None = Field(2.0, ge=0, description="the bumper gap to the car ahead")
    max_forced_braking_mps2: float | None = Field(3.0, gt=0, description="the braking of a car the ego moved in "
                                                  "front of (R157 5.2.5)")
    max_rear_braking_mps2: float | None = Field(3.0, gt=0, description="the braking the ego asks of the car "
                                                "behind it")
    min_rear_ttc_s: float | None = Field(1.0, gt=0, description="the car behind closing in on the ego")
    min_progress_ratio: float | None = Field(
        0.7, ge=0, le=2, description="the ego must make at least this share of the reference model's progress on "
        "the same seed: standing or crawling without cause fails (a queue that slows everyone fails nobody)")
    max_lane_changes_per_min: float | None = Field(6.0, gt=0, description="comfort: one lane change every 10 s "
                                                   "(the families' bound)")
    max_jerk_mps3: float | None = Field(None, gt=0, description="comfort: the ego's hardest jerk (null: reported "
                                        "only, as the critical families do)")
    max_short_gap_share: float | None = Field(
        0.1, ge=0, le=1, description="UN R157 5.2.3.3: the share of the moving time the ego follows closer than "
        "R157's minimum following distance for its speed without opening the gap (a car cutting in is not the "
        "ego's doing while it falls back); rollout/episode_judge.py")


class FrontierConfig(Section):
    """The frontier planner's search on this task (agents/lookahead.py): plans of meta-actions played ahead in
    SUMO itself, each judged on the task's criteria over the horizon. A plan holds the speed (the first action:
    IDLE, FASTER or SLOWER, then the continuation), or changes lane left or right at one of
    ``lane_change_times_s`` (and, with ``repeat_lane_change``, once more the same way a lane-change interval
    later): the plans searched at each decision are those sequences, the best one's actions are played for
    ``replan_every_s``, then the search runs again."""

    horizon_s: float = Field(10.0, ge=1, description="each plan is played this far ahead")
    lane_change_times_s: tuple[float, ...] = Field((0.0, 3.0, 6.0), description="when a plan's lane change "
                                                   "starts, from now (each inside the horizon)")
    repeat_lane_change: Bool = Field(False, description="plans that change lane twice the same way, the second a "
                                     "lane-change interval after the first (an exit across lanes)")
    continuation: Literal["faster", "idle"] = Field("faster", description="what fills a plan between its decisions")
    replan_every_s: float = Field(3.0, gt=0, description="the best plan's actions are played this long before the "
                                  "next search")
    lane_change_gain_m: float = Field(2.0, ge=0, description="a plan that changes lane must gain this much over "
                                      "the best that does not")
    lane_change_interval_s: float = Field(10.0, ge=0, description="no lane change within this long of the last "
                                          "(the judge's lane changes a minute)")
    route_lane_change_m: float = Field(0.0, ge=0, description="the route: each lane change the ego still owes it at "
                                       "a plan's end costs the plan this much progress")
    route_room_m: float = Field(0.0, ge=0, description="the route: a plan that ends owing lane changes with less "
                                "than this much road per change before its lane ends counts as stranded")
    env_overrides: dict[str, Any] = Field(
        default_factory=lambda: {"ego.target_speeds_mps": [0.0, 5.0, 10.0, 15.0, 20.0, 25.0, 30.0, 35.0, 40.0],
                                 "ego.longitudinal_safety": "idm", "ego.lane_change_safety": "mobil"},
        description="the lower level it drives through (default: a grid down to a standstill, IDM's distance, "
        "which keeps R157's following distance, and MOBIL's safety criterion on lane changes, as the reference's "
        "ego has; the plans are judged over the horizon besides)")

    @model_validator(mode="after")
    def _inside(self) -> "FrontierConfig":
        late = [t for t in self.lane_change_times_s if t < 0 or t >= self.horizon_s]
        if late:
            raise ValueError(f"lane_change_times_s {late[0]:g} must fall inside [0, horizon_s {self.horizon_s:g})")
        return self


class TaskConfig(Section):
    name: str
    description: str
    env: str = Field(description="the env config (a shipped name or a path, relative to the task file)")
    env_overrides: dict[str, Any] = Field(default_factory=dict, description="dotted keys over it")
    episode_s: float = Field(100.0, gt=0, description="the episode's length (simulation.episode_s)")
    progress: Literal["distance", "route_speed"] = Field("distance", description="what progress is here "
                                                          "(higher is better): distance, m, or route_speed, m/s")
    seeds: TaskSeeds = Field(default_factory=TaskSeeds)
    judge: JudgeConfig = Field(default_factory=JudgeConfig)
    frontier: FrontierConfig = Field(default_factory=FrontierConfig)
    tuned_reference: dict[str, float] | None = Field(
        None, description="reference_driver keys tuned on this task's development seeds ({}: the untuned reference "
        "won the search; null: not tuned yet, and --policy tuned_reference refuses the task)")

    _path: Path | None = PrivateAttr(None)  # the file it was loaded from (its env config is found beside it)

    @property
    def progress_unit(self) -> str:
        return PROGRESS_UNITS[self.progress]

    @property
    def path(self) -> Path:
        return self._path if self._path is not None else task_path(self.name)


def task_names() -> list[str]:
    return sorted(p.stem for p in TASKS_DIR.glob("*.yaml"))


def task_path(name: str | Path) -> Path:
    path = Path(name)
    if path.suffix in (".yaml", ".yml") or path.exists():
        return path
    shipped = TASKS_DIR / f"{name}.yaml"
    if not shipped.exists():
        import difflib

        close = difflib.get_close_matches(str(name), task_names(), n=1, cutoff=0.6)
        hint = f"did you mean {close[0]}? " if close else ""
        raise ConfigError(f"{name!r} is neither a task file nor a shipped task; {hint}the tasks: "
                          f"{', '.join(task_names())}")
    return shipped


def load_task(name: str | Path) -> TaskConfig:
    """A task by shipped name or path; errors name the file and the key."""
    path = task_path(name)
    data = load_yaml(path)
    data.setdefault("name", path.stem)
    try:
        task = TaskConfig(**data)
    except ValidationError as err:
        raise ConfigError(format_validation_error(err, str(path), TaskConfig)) from None
    task._path = path
    task_env(task)  # a bad road or override: said now, naming the task
    return task


def task_env(task: TaskConfig) -> EnvConfig:
    """The task's road and traffic: its env config with its overrides and its episode length."""
    path = task.path
    env = task.env
    local = (path.parent / env) if not Path(env).is_absolute() else Path(env)
    source = local if local.suffix in (".yaml", ".yml") and local.exists() else config_path(env, "env")
    try:
        base = load_config(source)
        overrides = {**task.env_overrides, "simulation.episode_s": task.episode_s}
        return make_config(base.model_dump(mode="json"), **overrides)
    except ConfigError as err:
        raise ConfigError(f"task {task.name} ({path}): {err}") from None


def task_training_env(task: TaskConfig, agent_env: EnvConfig) -> EnvConfig:
    """The env an agent trains in on ``task`` (``train --task``): the task's road, traffic and episode length, with
    the agent's observation, controller, reward and SUMO options (those of its own env config)."""
    return make_config(task_env(task).model_dump(mode="json"),
                       **{key: config_value(agent_env, key) for key in (*AGENT_VIEW_KEYS, "reward", *RUNTIME_KEYS)})


def task_digest(task: TaskConfig) -> str:
    """What makes a task's episodes: its file's contents as parsed (its road, traffic, seeds, judge and baselines'
    parameters), and the env config it names."""
    digest = hashlib.sha256(task.model_dump_json().encode())
    digest.update(task_env(task).model_dump_json().encode())
    return digest.hexdigest()[:16]
