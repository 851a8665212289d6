"""The look-ahead planner (``--policy lookahead``): at each decision it plays every meta-action a few
seconds ahead in SUMO itself and takes the fastest one that keeps every criterion.

It is privileged (it sees the traffic's future exactly as SUMO will play it) and slow (each decision
plays every candidate ``horizon_s`` ahead), and it answers one question: how fast can a driver
that keeps the criteria be in this traffic? It drives through the lower level of its config
(``configs/policies/lookahead.yaml``: a speed grid down to 0 m/s and the safety layer's RSS distance,
``ego.longitudinal_safety: rss``), so it is the frontier of learned tactics on that layer.

How a decision is made: the planner's own simulation runs in a worker process (libsumo runs one
simulation per process), on the same config and seed as the episode, and plays every action the
episode takes: an episode is a deterministic function of its seed and its actions, so the mirror is
exactly where the episode is. Each meaningful action is played in a fork of that process (the OS
copies the simulation whole; no saved state to trust; where the OS cannot fork, in a replay of the
episode so far): the action, then ``horizon_s - 1`` seconds of the continuation (FASTER), measuring
what the critical scenarios judge over that span: a collision, the time to collision and gap ahead,
the braking forced on a new follower and asked of the car behind. Of the candidates that violate none, the one that gets furthest wins; a lane change
must gain ``lane_change_gain_m`` over the best in-lane candidate, and none starts within
``lane_change_interval_s`` of the last one. If every candidate violates something, the one with the
fewest violations (then the largest time to collision) wins.

The frontier planner (``--policy frontier``, a benchmark task's ``frontier:`` section, config/task.py) is the
same machinery searching further: its plans hold the speed or change lane at one of several times (see
:func:`plans`), each played ``horizon_s`` ahead and judged on the task's criteria, the route's outstanding
lane changes charged at a plan's end; the best plan's actions are played for ``replan_every_s`` before the
next search. It drives through IDM's distance and MOBIL's lane-change safety (the task's ``env_overrides``).
"""

from __future__ import annotations

import math
import multiprocessing
import os
import pickle
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from highway_sumo import interrupts
from highway_sumo.config import PACKAGED_CONFIGS, EnvConfig, load_yaml, make_config
from highway_sumo.env.actions import MetaAction
from highway_sumo.errors import ConfigError

SETTINGS_FILE = PACKAGED_CONFIGS / "policies" / "lookahead.yaml"
LANE_CHANGES = (MetaAction.LANE_LEFT, MetaAction.LANE_RIGHT)


@dataclass(frozen=True)
class LookaheadSettings:
    horizon_s: float = 8.0
    continuation: str = "faster"  # what follows the candidate action over the horizon: FASTER, or IDLE
    lane_change_gain_m: float = 2.0
    lane_change_interval_s: float = 10.0
    min_ttc_s: float = 1.0
    min_gap_m: float = 2.0
    max_forced_braking_mps2: float = 3.0
    max_rear_braking_mps2: float = 3.0
    # The frontier planner's search (a benchmark task's ``frontier``, config/task.py); the defaults are the
    # look-ahead's one decision a second. With lane_change_times_s, the plans are: hold the speed (IDLE, FASTER or
    # SLOWER, then the continuation), or change lane at one of those times (see :func:`plans`).
    lane_change_times_s: tuple[float, ...] = ()
    repeat_lane_change: bool = False
    replan_every_s: float = 1.0  # the best plan's actions are played this long before the next search
    stranding: bool = False  # a plan that ends at a lane's end off the route violates
    route_lane_change_m: float = 0.0  # each lane change owed to the route at a plan's end costs this much
    route_room_m: float = 0.0  # owing changes with less road than this per change left: counted as stranded


def settings_from(planner: dict, source: str) -> LookaheadSettings:
    """LookaheadSettings from a mapping (the planner section of a config), errors naming ``source``."""
    unknown = set(planner) - set(LookaheadSettings.__dataclass_fields__)
    if unknown:
        raise ConfigError(f"{source}: planner: unknown key(s) {sorted(unknown)}")
    values = {}
    for key, value in planner.items():
        if key == "lane_change_times_s":
            values[key] = tuple(float(t) for t in value)
        elif key in ("continuation", "stranding", "repeat_lane_change"):
            values[key] = value
        else:
            values[key] = float(value)
    settings = LookaheadSettings(**values)
    if settings.continuation not in ("faster", "idle"):
        raise ConfigError(f"{source}: planner.continuation {settings.continuation!r}: faster or idle")
    if settings.horizon_s < 1:
        raise ConfigError(f"{source}: planner.horizon_s {settings.horizon_s:g}: plan at least one second ahead")
    return settings


def frontier_settings(task: str | None = None) -> tuple[LookaheadSettings, dict]:
    """The frontier planner of a benchmark ``task`` (its ``frontier`` search, judged on its ``judge``'s
    thresholds; config/task.py), or of the defaults there without one, and the env overrides it drives with."""
    from highway_sumo.config.task import FrontierConfig, JudgeConfig, load_task

    if task is None:
        frontier, judge = FrontierConfig(), JudgeConfig()
    else:
        loaded = load_task(task)
        frontier, judge = loaded.frontier, loaded.judge
    planner = {"horizon_s": frontier.horizon_s, "continuation": frontier.continuation,
               "lane_change_gain_m": frontier.lane_change_gain_m,
               "lane_change_interval_s": frontier.lane_change_interval_s,
               "min_ttc_s": judge.min_ttc_s or 0.0, "min_gap_m": judge.min_gap_m or 0.0,
               "max_forced_braking_mps2": judge.max_forced_braking_mps2 or math.inf,
               "max_rear_braking_mps2": judge.max_rear_braking_mps2 or math.inf,
               "lane_change_times_s": frontier.lane_change_times_s,
               "repeat_lane_change": frontier.repeat_lane_change, "replan_every_s": frontier.replan_every_s,
               "stranding": judge.stranding, "route_lane_change_m": frontier.route_lane_change_m,
               "route_room_m": frontier.route_room_m}
    return settings_from(planner, f"task {task}'s frontier"), dict(frontier.env_overrides)


def load_settings() -> tuple[LookaheadSettings, dict]:
    """The planner's settings and the env overrides it drives with, from configs/policies/lookahead.yaml."""
    data = load_yaml(SETTINGS_FILE)
    return settings_from(dict(data.get("planner", {})), str(SETTINGS_FILE)), dict(data.get("env_overrides", {}))


@dataclass
class _Outcome:
    action: int  # the plan's first action
    violations: int
    collision: bool
    min_ttc_s: float
    distance: float  # how far the plan got over the horizon (an arrival credited, see _Planner._rollout)
    plan: tuple[int, ...] = ()  # every action of the plan (empty: the action, then the continuation)
    violated: frozenset[str] = frozenset()  # the criteria it violates (their count: violations)

    @property
    def changes_lane(self) -> bool:
        return any(a in LANE_CHANGES for a in (self.plan or (self.action,)))


def _violated(safety: dict, collision: bool, s: LookaheadSettings, stranded: bool = False) -> frozenset[str]:
    checks = {"collision": collision, "min_ttc_s": safety["min_ttc_s"] < s.min_ttc_s,
              "min_gap_m": safety["min_gap_m"] < s.min_gap_m,
              "forced_braking": safety["forced_braking_mps2"] > s.max_forced_braking_mps2,
              "rear_braking": safety["rear_braking_mps2"] > s.max_rear_braking_mps2,
              "stranding": s.stranding and stranded}
    return frozenset(name for name, violated in checks.items() if violated)


def choose_outcome(outcomes: list[_Outcome], settings: LookaheadSettings, lane_change_allowed: bool) -> _Outcome:
    """The decision rule over the plans' outcomes (pure: tested on its own). With the frontier's plans
    (``lane_change_times_s``), a criterion that every plan violates is the traffic's doing, not a plan's (the
    cars behind braking in a jam whatever the ego does): it does not tell the plans apart."""
    candidates = [o for o in outcomes if lane_change_allowed or o.action not in LANE_CHANGES]
    if settings.lane_change_times_s and all(o.violated for o in candidates):
        common = frozenset.intersection(*(o.violated for o in candidates))
        candidates = [replace(o, violated=o.violated - common, violations=len(o.violated - common))
                      for o in candidates]
    safe = [o for o in candidates if o.violations == 0]
    if not safe:
        return min(candidates, key=lambda o: (o.violations, -o.min_ttc_s, -o.distance))
    in_lane = [o for o in safe if not o.changes_lane]
    best_in_lane = max((o.distance for o in in_lane), default=-math.inf)
    best = max(safe, key=lambda o: (o.distance - (settings.lane_change_gain_m if o.changes_lane else 0.0),
                                    o.action == MetaAction.IDLE))
    if best.changes_lane and best.distance < best_in_lane + settings.lane_change_gain_m:
        best = max(in_lane, key=lambda o: (o.distance, o.action == MetaAction.IDLE))
    return best


def choose(outcomes: list[_Outcome], settings: LookaheadSettings, lane_change_allowed: bool) -> int:
    """The first action of :func:`choose_outcome`'s plan."""
    return choose_outcome(outcomes, settings, lane_change_allowed).action


def plans(first_actions: list[int], settings: LookaheadSettings, period_s: float,
          since_lane_change_s: float) -> list[tuple[int, ...]]:
    """The sequences searched, ``horizon_s`` long: without ``lane_change_times_s``, each allowed first action, then
    the continuation (the look-ahead); with them, each allowed first action that keeps the lane, then the
    continuation, and each lane change (left, right) started at each of those times with the continuation
    around it (with ``repeat_lane_change``, also twice the same way, one lane-change interval apart). A lane
    change is tried only where it is allowed now (``first_actions``, the action mask) or, later, where the
    lane-change interval has run out by then."""
    steps = max(1, round(settings.horizon_s / period_s))
    then = int(MetaAction.FASTER if settings.continuation == "faster" else MetaAction.IDLE)
    if not settings.lane_change_times_s:
        return [tuple([first] + [then] * (steps - 1)) for first in first_actions]
    out = [tuple([first] + [then] * (steps - 1)) for first in first_actions if first not in LANE_CHANGES]
    gap = max(1, round(settings.lane_change_interval_s / period_s))
    for change in LANE_CHANGES:
        for at_s in settings.lane_change_times_s:
            at = round(at_s / period_s)
            if at == 0 and int(change) not in first_actions:
                continue
            if at > 0 and since_lane_change_s + at * period_s < settings.lane_change_interval_s:
                continue
            times = [at] + ([at + gap] if settings.repeat_lane_change and at + gap < steps else [])
            for count in range(1, len(times) + 1):
                plan = [then] * steps
                for k in times[:count]:
                    plan[k] = int(change)
                if tuple(plan) not in out:
                    out.append(tuple(plan))
    return out


class _Planner:
    """The worker side: a mirror of the episode in its own simulation, which plays every action the episode
    takes; each plan is played in a fork of it (the simulation copied whole, exactly, by the OS), or,
    where the OS cannot fork, in a replay of the episode so far."""

    def __init__(self, settings: LookaheadSettings):
        self.settings = settings
        self.env = None
        self.config_json: dict | None = None
        self.seed = 0
        self.history: list[int] = []
        self.committed: list[int] = []  # the rest of the chosen plan's actions before the next search
        self.info: dict = {}
        self.running = False
        self.forks = hasattr(os, "fork")

    def start(self, config_json: dict, seed: int) -> None:
        from highway_sumo.env.highway_env import HighwaySumoEnv

        config_json = dict(config_json, sumo=dict(config_json.get("sumo", {}), ssm_output=None))
        if config_json != self.config_json:
            if self.env is not None:
                self.env.close()
            self.env = HighwaySumoEnv(make_config(config_json, source="the lookahead planner's scenario"),
                                      measure_safety=True)
            self.config_json = config_json
        self.seed, self.history, self.committed = seed, [], []
        _, self.info = self.env.reset(seed=seed)
        self.running = True

    def _step(self, action: int) -> None:
        _, _, terminated, truncated, self.info = self.env.step(action)
        self.history.append(action)
        self.running = not (terminated or truncated)

    def _rollout(self, plan: tuple[int, ...]) -> _Outcome:
        """``plan`` played from where the mirror is, measured over it alone. An arrival at the destination
        ends it early: the rest of the horizon is credited at the top speed, so that arriving beats driving
        on and arriving sooner beats arriving later."""
        start = self.info["distance"]
        self.env.sim.safety.new_record()
        info, collided, credit = self.info, False, 0.0
        period = self.env.config.simulation.policy_period_s
        for k, action in enumerate(plan):
            _, _, terminated, truncated, info = self.env.step(action)
            collided = collided or info["collision"]
            if terminated or truncated:
                if info["arrived"]:
                    credit = (len(plan) - k - 1) * period * self.env.config.ego.max_speed_mps
                break
        safety = info["safety"]
        stranded, progress = info["stranded"], info["distance"] - start + credit
        if not (collided or stranded or info["arrived"]) and (self.settings.route_lane_change_m
                                                               or self.settings.route_room_m):
            owed, ahead = self.env.sim.ego_route_debt()  # the route beyond the horizon
            progress -= owed * self.settings.route_lane_change_m
            stranded = owed > 0 and ahead < owed * self.settings.route_room_m
        violated = _violated(safety, collided, self.settings, stranded)
        return _Outcome(plan[0], len(violated), collided, safety["min_ttc_s"], progress, plan, violated)

    def _forked(self, plans: list[tuple[int, ...]]) -> list[_Outcome]:
        children, me = [], os.getpid()
        for plan in plans:
            read, write = os.pipe()
            pid = os.fork()
            if pid == 0:  # the child: a copy of the mirror, played one way and thrown away
                interrupts.end_with_forking_parent(me)
                os.close(read)
                try:
                    payload = pickle.dumps(self._rollout(plan))
                except BaseException as err:  # noqa: BLE001 - reported through the pipe
                    payload = pickle.dumps(RuntimeError(f"{type(err).__name__}: {err}"))
                with os.fdopen(write, "wb") as out:
                    out.write(payload)
                os._exit(0)
            os.close(write)
            children.append((pid, read))
        outcomes = []
        for pid, read in children:
            with os.fdopen(read, "rb") as handle:
                outcome = pickle.loads(handle.read())
            os.waitpid(pid, 0)
            if isinstance(outcome, Exception):
                raise outcome
            outcomes.append(outcome)
        return outcomes

    def _replayed(self, plans: list[tuple[int, ...]]) -> list[_Outcome]:
        outcomes, history = [], list(self.history)
        for plan in plans:
            self.start(self.config_json, self.seed)
            for past in history:
                self._step(past)
            outcomes.append(self._rollout(plan))
        self.start(self.config_json, self.seed)
        for past in history:
            self._step(past)
        return outcomes

    def decide(self, history: list[int], distance: float) -> int:
        """The next action after ``history`` (the actions the episode took, the mirror's own so far), the
        episode's ego having driven ``distance``: the mirror must be where the episode is."""
        if history != self.history or abs(distance - self.info["distance"]) > 1e-6:
            raise RuntimeError(f"the planner's mirror left the episode: {len(self.history)} actions and "
                               f"{self.info['distance']:.6f} m, the episode {len(history)} and {distance:.6f} m")
        if not self.running:
            return int(MetaAction.IDLE)
        if self.committed:  # the chosen plan goes on until the next search
            action = self.committed.pop(0)
            self._step(action)
            return action
        period = self.env.config.simulation.policy_period_s
        changes = [k for k, a in enumerate(history) if a in LANE_CHANGES]
        since = math.inf if not changes else (len(history) - changes[-1]) * period
        allowed = since >= self.settings.lane_change_interval_s
        actions = [int(a) for a in MetaAction if self.info["action_mask"][a]]
        searched = plans(actions, self.settings, period, since)
        outcomes = self._forked(searched) if self.forks else self._replayed(searched)
        best = choose_outcome(outcomes, self.settings, allowed)
        keep = max(1, round(self.settings.replan_every_s / period))
        self.committed = list(best.plan[1:keep])
        self._step(best.action)  # the episode takes it: so does the mirror
        return best.action

    def close(self) -> None:
        if self.env is not None:
            self.env.close()


def _serve(conn, settings: LookaheadSettings) -> None:
    interrupts.end_with_parent()
    planner = _Planner(settings)
    try:
        while True:
            message = conn.recv()
            if message[0] == "start":
                planner.start(message[1], message[2])
                conn.send(("ok", None))
            elif message[0] == "decide":
                try:
                    conn.send(("ok", planner.decide(message[1], message[2])))
                except Exception as err:  # noqa: BLE001 - reported to the driving process, which raises it
                    conn.send(("error", f"{type(err).__name__}: {err}"))
            else:
                break
    except (EOFError, KeyboardInterrupt):
        pass
    finally:
        planner.close()


class LookaheadPolicy:
    """``policy(obs, info) -> action`` that plans by look-ahead; ``start_episode`` (called by
    rollout/episode.py's ``run_episode``) tells it the episode's config and seed."""

    def __init__(self, settings: LookaheadSettings | None = None):
        self.settings = settings or load_settings()[0]
        self._conn = None
        self._process = None
        self.history: list[int] = []

    def _ask(self, message: tuple) -> Any:
        if self._process is None or not self._process.is_alive():
            context = multiprocessing.get_context("spawn")
            self._conn, child = context.Pipe()
            self._process = context.Process(target=_serve, args=(child, self.settings), daemon=True,
                                            name="lookahead-planner")
            with interrupts.children_ignore_ctrl_c():  # a Ctrl-C to the process group is the driving process's
                self._process.start()
            child.close()
        try:
            self._conn.send(message)
            status, value = self._conn.recv()
        except (EOFError, ConnectionError) as err:
            raise RuntimeError(f"the lookahead planner's process ended ({type(err).__name__}); it plans in a "
                               "process of its own, which the main module must allow (run from a file)") from None
        if status == "error":
            raise RuntimeError(f"the lookahead planner failed: {value}")
        return value

    def start_episode(self, config: EnvConfig, seed: int) -> None:
        self.history = []
        self._ask(("start", config.model_dump(mode="json"), int(seed)))

    def __call__(self, obs: np.ndarray, info: dict) -> int:
        action = int(self._ask(("decide", list(self.history), float(info["distance"]))))
        self.history.append(action)
        return action

    def close(self) -> None:
        if self._process is not None and self._process.is_alive():
            self._conn.send(("stop",))
            self._process.join(timeout=10)
            if self._process.is_alive():
                self._process.kill()
        self._process = None

    def __del__(self):
        try:
            self.close()
        except Exception:  # noqa: BLE001 - at interpreter exit the pipe may be gone already
            pass
