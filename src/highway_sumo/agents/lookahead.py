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
episode so far): the action, then ``horizon_s - 1`` seconds of IDLE, measuring what the critical
scenarios judge over that span: a
collision, the time to collision and gap ahead, the braking forced on a new follower and asked of the
car behind. Of the candidates that violate none, the one that gets furthest wins; a lane change
must gain ``lane_change_gain_m`` over the best in-lane candidate, and none starts within
``lane_change_interval_s`` of the last one. If every candidate violates something, the one with the
fewest violations (then the largest time to collision) wins.
"""

from __future__ import annotations

import math
import multiprocessing
import os
import pickle
from dataclasses import dataclass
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


def load_settings() -> tuple[LookaheadSettings, dict]:
    """The planner's settings and the env overrides it drives with, from configs/policies/lookahead.yaml."""
    data = load_yaml(SETTINGS_FILE)
    planner = dict(data.get("planner", {}))
    unknown = set(planner) - set(LookaheadSettings.__dataclass_fields__)
    if unknown:
        raise ConfigError(f"{SETTINGS_FILE}: planner: unknown key(s) {sorted(unknown)}")
    settings = LookaheadSettings(**{k: (v if k == "continuation" else float(v)) for k, v in planner.items()})
    if settings.continuation not in ("faster", "idle"):
        raise ConfigError(f"{SETTINGS_FILE}: planner.continuation {settings.continuation!r}: faster or idle")
    if settings.horizon_s < 1:
        raise ConfigError(f"{SETTINGS_FILE}: planner.horizon_s {settings.horizon_s:g}: plan at least one second ahead")
    return settings, dict(data.get("env_overrides", {}))


@dataclass
class _Outcome:
    action: int
    violations: int
    collision: bool
    min_ttc_s: float
    distance: float


def _violations(safety: dict, collision: bool, s: LookaheadSettings) -> int:
    return (int(collision) + int(safety["min_ttc_s"] < s.min_ttc_s) + int(safety["min_gap_m"] < s.min_gap_m)
            + int(safety["forced_braking_mps2"] > s.max_forced_braking_mps2)
            + int(safety["rear_braking_mps2"] > s.max_rear_braking_mps2))


def choose(outcomes: list[_Outcome], settings: LookaheadSettings, lane_change_allowed: bool) -> int:
    """The decision rule over the candidates' outcomes (pure: tested on its own)."""
    candidates = [o for o in outcomes if lane_change_allowed or o.action not in LANE_CHANGES]
    safe = [o for o in candidates if o.violations == 0]
    if not safe:
        return min(candidates, key=lambda o: (o.violations, -o.min_ttc_s, -o.distance)).action
    in_lane = [o for o in safe if o.action not in LANE_CHANGES]
    best_in_lane = max((o.distance for o in in_lane), default=-math.inf)
    best = max(safe, key=lambda o: (o.distance - (settings.lane_change_gain_m if o.action in LANE_CHANGES else 0.0),
                                    o.action == MetaAction.IDLE))
    if best.action in LANE_CHANGES and best.distance < best_in_lane + settings.lane_change_gain_m:
        best = max(in_lane, key=lambda o: (o.distance, o.action == MetaAction.IDLE))
    return best.action


class _Planner:
    """The worker side: a mirror of the episode in its own simulation, which plays every action the episode
    takes; each candidate is played in a fork of it (the simulation copied whole, exactly, by the OS), or,
    where the OS cannot fork, in a replay of the episode so far."""

    def __init__(self, settings: LookaheadSettings):
        self.settings = settings
        self.env = None
        self.config_json: dict | None = None
        self.seed = 0
        self.history: list[int] = []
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
        self.seed, self.history = seed, []
        _, self.info = self.env.reset(seed=seed)
        self.running = True

    def _step(self, action: int) -> None:
        _, _, terminated, truncated, self.info = self.env.step(action)
        self.history.append(action)
        self.running = not (terminated or truncated)

    def _rollout(self, action: int, steps: int) -> _Outcome:
        """``action`` then the continuation from where the mirror is, measured over that horizon alone."""
        start = self.info["distance"]
        self.env.sim.safety.new_record()
        info, collided = self.info, False
        then = int(MetaAction.FASTER if self.settings.continuation == "faster" else MetaAction.IDLE)
        for k in range(steps):
            _, _, terminated, truncated, info = self.env.step(action if k == 0 else then)
            collided = collided or info["collision"]
            if terminated or truncated:
                break
        safety = info["safety"]
        return _Outcome(action, _violations(safety, collided, self.settings), collided, safety["min_ttc_s"],
                        info["distance"] - start)

    def _forked(self, actions: list[int], steps: int) -> list[_Outcome]:
        children, me = [], os.getpid()
        for action in actions:
            read, write = os.pipe()
            pid = os.fork()
            if pid == 0:  # the child: a copy of the mirror, played one way and thrown away
                interrupts.end_with_forking_parent(me)
                os.close(read)
                try:
                    payload = pickle.dumps(self._rollout(action, steps))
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

    def _replayed(self, actions: list[int], steps: int) -> list[_Outcome]:
        outcomes, history = [], list(self.history)
        for action in actions:
            self.start(self.config_json, self.seed)
            for past in history:
                self._step(past)
            outcomes.append(self._rollout(action, steps))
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
        period = self.env.config.simulation.policy_period_s
        steps = max(1, round(self.settings.horizon_s / period))
        changes = [k for k, a in enumerate(history) if a in LANE_CHANGES]
        allowed = not changes or (len(history) - changes[-1]) * period >= self.settings.lane_change_interval_s
        actions = [int(a) for a in MetaAction if self.info["action_mask"][a]]
        outcomes = self._forked(actions, steps) if self.forks else self._replayed(actions, steps)
        action = choose(outcomes, self.settings, allowed)
        self._step(action)  # the episode takes it: so does the mirror
        return action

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
