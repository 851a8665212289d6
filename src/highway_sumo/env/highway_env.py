"""``HighwaySumo-v0``: the Gymnasium environment of the paper scenario on SUMO.

One ``step`` is one policy period (1 s): the meta-action sets the ego's targets, then the
simulation runs at 20 Hz with the lower-level controller and MOBIL traffic. The episode
terminates on an ego collision or arrival, and is truncated after ``episode_s`` (100 s). On a
network (``road.network``: a merge, a lane drop, an exit, a net of your own) it also terminates
when the ego is stranded at the end of a lane that does not lead along its route
(``info["stranded"]``): it then forfeits the rest of the episode, as after a collision.

With ``ego.driver: reference`` the paper's reference model (IDM + MOBIL, same parameters as the
traffic) drives the ego and the action passed to ``step`` is ignored; ``info["action"]`` then
records the meta-action that matches what the reference did, so both compare one to one. The same
holds for ``ego.driver: competent`` (UN R157's careful and competent driver, sim/ego_driver.py),
and for highway-env's acceleration actions (``action.type`` continuous or discrete,
env/acceleration_actions.py). ``observation.type`` picks highway-env's Kinematics-like rows (the default),
OccupancyGrid or TimeToCollision (env/observation.py). As in highway-env,
``env.unwrapped.configure({...})`` changes the configuration, validated, from the next reset.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import gymnasium as gym
from gymnasium.utils import EzPickle
import numpy as np

from highway_sumo.config import EnvConfig, load_config, make_config
from highway_sumo.errors import ConfigError
from highway_sumo.env.acceleration_actions import AccelerationActions
from highway_sumo.env.actions import N_ACTIONS, MetaAction, UpperLevel, action_index, nearest_speed_index
from highway_sumo.env.observation import make_observer
from highway_sumo.env.render import FrameRenderer
from highway_sumo.env.reward import Reward, StepReward, needs_rear_braking, needs_safety_measures
from highway_sumo.sim.session import display_available
from highway_sumo.sim.simulation import AdvanceResult, HighwaySimulation

# A reference step counts as FASTER / SLOWER when its speed changed by more than this.
REFERENCE_SPEED_CHANGE_MPS = 0.5


class HighwaySumoEnv(gym.Env, EzPickle):
    """The paper's highway in SUMO behind Gymnasium's API (README "Using the environment").

    Pickling keeps the constructor's arguments (Gymnasium's EzPickle, as its MuJoCo envs do): an
    unpickled env is a new one with the same configuration, to be reset.
    """

    metadata = {"render_modes": ["rgb_array", "human"], "render_fps": 1}

    def __init__(self, config: EnvConfig | dict | str | Path | None = None, fcd_output: str | Path | None = None,
                 render_mode: str | None = None, measure_safety: bool = False, **overrides: Any):
        """``measure_safety``: measure a critical scenario's criteria at every simulation step
        (sim/safety.py) into ``info["safety"]``; off by default, since it reads every vehicle each step."""
        EzPickle.__init__(self, config, fcd_output, render_mode, measure_safety, **overrides)
        self._setup(config, fcd_output, render_mode, measure_safety, overrides)

    def _setup(self, config, fcd_output, render_mode, measure_safety: bool, overrides: dict) -> None:
        if render_mode not in (None, *self.metadata["render_modes"]):
            raise ConfigError(f"render_mode {render_mode!r} is not supported: use 'rgb_array' (a top-down frame), "
                              "'human' (sumo-gui, through TraCI) or None")
        self.render_mode = render_mode
        if isinstance(config, EnvConfig):
            config = make_config(config.model_dump(), **overrides) if overrides else config
        elif isinstance(config, dict):
            config = make_config(config, **overrides)
        else:
            config = load_config(config, **overrides)
        self.config = config
        # Chosen once: a built-in driver (the reference model, the competent driver) drives and the
        # actions are ignored, or the meta-actions drive.
        self.built_in_driver = config.ego.driver != "agent"
        # human: SUMO runs as sumo-gui (TraCI), which draws every step itself; it starts at the first reset.
        self.sim: HighwaySimulation | None = HighwaySimulation(
            config, fcd_output=fcd_output, gui=render_mode == "human", measure_safety=measure_safety,
            measure_forced_braking=needs_safety_measures(config), measure_rear_braking=needs_rear_braking(config))
        self.reward_model = Reward(config, self.sim.road.lanes)
        self.observer = make_observer(config, self.sim.road)
        self.observation_space = self.observer.space
        # None: the meta-actions (env/actions.py); else highway-env's acceleration actions
        self.accel_actions = AccelerationActions(config) if config.action.type != "meta" else None
        self.action_space = self.accel_actions.space if self.accel_actions else gym.spaces.Discrete(N_ACTIONS)
        self.renderer = FrameRenderer(config, self.sim.road)
        # "human" is listed where sumo-gui can open a window (tools like check_env try every listed mode).
        modes = [m for m in self.metadata["render_modes"] if m != "human" or display_available()]
        self.metadata = {**self.metadata, "render_modes": modes, "render_fps": 1.0 / config.simulation.policy_period_s}
        self.upper = UpperLevel(self.sim.road.lanes, config.ego.target_speeds_mps)
        self._construction = (fcd_output, measure_safety)  # what configure() builds again with
        self._policy_steps = 0
        self.episode_seed = -1  # the reset seed of this episode (-1: reset without one)
        self._running = False  # an episode is under way: reset succeeded and it has not ended
        self._was_reset = False  # a reset succeeded once: there is a road to draw and a mask to read
        # Read once a policy step: the lanes the mask forbids (ego.lane_change_safety) and the lanes a
        # lane change into would be unsafe for (reward.unsafe_lane_change_cost).
        self._unsafe_lanes: frozenset[int] = frozenset()
        self._risky_lanes: frozenset[int] = frozenset()

    # --------------------------------------------------------------------------------- api
    def configure(self, config: dict) -> None:
        """highway-env's ``env.unwrapped.configure(dict)``: merge ``config`` (nested sections or dotted
        keys of this env's config) into the configuration, validated like every config; it takes effect
        from the next ``reset()``, which an episode under way needs now. The spaces change with it."""
        if not isinstance(config, dict):
            raise ConfigError(f"configure({config!r}): give a dict of config keys, e.g. "
                              "{'observation': {'type': 'occupancy_grid'}}")
        merged = make_config(self.config.model_dump(mode="json"), source="configure(...)", **config)
        fcd_output, measure_safety = self._construction
        # Built once aside first (no SUMO starts before a reset): a config that fails there (a net_file that
        # is not a network) leaves this env as it was.
        probe = make_config(merged.model_dump(mode="json"), **{"sumo.backend": "traci"})  # starts no SUMO either way
        HighwaySumoEnv(probe, fcd_output, None, measure_safety).close()
        self.close()
        EzPickle.__init__(self, merged, fcd_output, self.render_mode, measure_safety)
        self._setup(merged, fcd_output, self.render_mode, measure_safety, {})

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        if options is not None and not isinstance(options, dict):
            raise ConfigError(f"reset(options={options!r}): options must be a dict (this env takes none)")
        if options:  # a typo'd option would otherwise be ignored without a word
            raise ConfigError(f"reset(options=...): unknown option(s) {sorted(map(str, options))}; this env takes "
                              "none (the scenario is its config: HighwaySumoEnv(config, **overrides))")
        if seed is not None and (isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0):
            raise ConfigError(f"reset(seed={seed!r}): a seed is an integer >= 0")
        seed = None if seed is None else int(seed)  # a numpy integer too (Gymnasium takes a Python int)
        super().reset(seed=seed)
        self.episode_seed = -1 if seed is None else seed
        sim = self._simulation()
        self._running = False  # stays so if the reset fails
        sim.reset(self.np_random, seed)
        self._running = self._was_reset = True
        self.upper.reset(sim.ego_lane(), sim.ego_speed())
        sim.set_ego_targets(self.upper.lane, self.upper.target_speed)
        self._policy_steps = 0
        self.reward_model.reset()
        with sim.one_read_per_instant():
            self._read_unsafe_lanes()
            table = sim.vehicle_table()
            obs = self.observer.observe(table, sim.ego_start, self._speed_index())
        return obs, self._info(None, AdvanceResult(), None, time_headway=table.ego_time_gap(self.config.vehicle.length_m))

    def step(self, action):
        sim = self._simulation()
        command = self.accel_actions.decode(action) if self.accel_actions else None
        action = action_index(action) if command is None else None
        if not self._running:
            raise RuntimeError("no episode is running: call reset() first (after the end of an episode, or a "
                               "failed reset)")
        speed_before = sim.ego_speed()
        risky_lanes = self._risky_lanes  # as they were when the action was chosen
        if self.built_in_driver:
            executed = None
        elif command is not None:  # an acceleration action: its lane intent goes through the upper level
            self.upper.apply(command.lane_action, sim.ego_lane(), sim.ego_changing_lane(), self._unsafe_lanes,
                             sim.ego_lane_bounds())
            sim.set_ego_targets(self.upper.lane, self.upper.target_speed, command.acceleration)
            executed = None
        else:
            executed = self.upper.apply(action, sim.ego_lane(), sim.ego_changing_lane(), self._unsafe_lanes,
                                        sim.ego_lane_bounds())
            sim.set_ego_targets(self.upper.lane, self.upper.target_speed)
        result = sim.advance(self.config.simulation.steps_per_action)
        self._policy_steps += 1
        if executed is None:
            executed = self._reference_action(result, speed_before, sim.ego_speed())

        with sim.one_read_per_instant():  # the table and the unsafe lanes' snapshot: one read of SUMO
            speed = sim.ego_speed()
            table = sim.vehicle_table()
            started = executed in (MetaAction.LANE_LEFT, MetaAction.LANE_RIGHT)
            remaining = self.config.simulation.max_policy_steps - self._policy_steps
            step = self.reward_model.step(
                result.collision is not None, speed, sim.ego_lane_from_right(), table, started,
                started and self.upper.lane in risky_lanes,  # the lane it set out for
                None if sim.safety is None else sim.safety.record, result.arrived, remaining, result.stranded)
            terminated = result.collision is not None or result.arrived or result.stranded
            truncated = not terminated and remaining <= 0
            self._running = not (terminated or truncated)
            self._read_unsafe_lanes()
            obs = self.observer.observe(table, sim.ego_start, self._speed_index())
        info = self._info(executed, result, step, table.ego_time_gap(self.config.vehicle.length_m))
        return obs, step.reward, terminated, truncated, info

    def render(self):
        """An RGB frame (H, W, 3) of the road around the ego, with ``render_mode="rgb_array"``."""
        if self.render_mode is None:
            gym.logger.warn("render() without a render_mode: make the env with render_mode='rgb_array'")
            return None
        if self.render_mode == "human":
            return None  # sumo-gui draws the simulation as it runs
        return self.renderer.frame(self._simulation_after_reset("render").vehicle_table())

    def close(self):
        if self.sim is not None:
            self.sim.close()
            self.sim = None

    # ----------------------------------------------------------------------------- helpers
    def _speed_index(self) -> int:
        """The ego's target-speed index (the TTC grid's middle row): the meta-actions' own, else the grid
        speed nearest to the ego's."""
        if self.built_in_driver or self.accel_actions:
            return nearest_speed_index(self.config.ego.target_speeds_mps, self._simulation().ego_speed())
        return self.upper.speed_index

    def _simulation(self) -> HighwaySimulation:
        if self.sim is None:
            raise RuntimeError("the environment is closed")
        return self.sim

    def _simulation_after_reset(self, call: str) -> HighwaySimulation:
        sim = self._simulation()
        if not self._was_reset:
            raise gym.error.ResetNeeded(f"cannot call env.{call}() before calling env.reset()")
        return sim

    def _read_unsafe_lanes(self) -> None:
        """The lanes the ego may not enter until the next step (``ego.lane_change_safety``), and those
        whose entry would cost ``reward.unsafe_lane_change_cost``."""
        ego = self.config.ego
        safety = ego.lane_change_safety
        costs = self.config.reward.unsafe_lane_change_cost > 0
        self._unsafe_lanes = self._risky_lanes = frozenset()
        if self.built_in_driver or not self._running:
            return
        sim = self._simulation()
        if safety != "none" or costs:
            refused_by_mobil, unsafe = sim.unsafe_ego_lanes()
            self._risky_lanes = unsafe if costs else frozenset()
            self._unsafe_lanes = {"none": frozenset(), "mobil": refused_by_mobil, "mobil_and_ego": unsafe,
                                  "mobil_and_rss": frozenset()}[safety]
        if safety == "mobil_and_rss":
            self._unsafe_lanes = sim.rss_unsafe_ego_lanes()
        if ego.lane_change_interval_s > 0 and sim.ego_lane_change_recent(ego.lane_change_interval_s):
            low, high = sim.ego_lane_bounds()  # too soon after the last: no lane change at all
            self._unsafe_lanes = frozenset(range(low, high + 1))

    def action_mask(self) -> np.ndarray:
        """Which of the five meta-actions would do something now (the others act as IDLE); with an
        acceleration action type every action counts (all True: one per discrete action, or per axis)."""
        sim = self._simulation_after_reset("action_mask")
        if self.accel_actions:
            space = self.action_space
            return np.ones(space.n if isinstance(space, gym.spaces.Discrete) else space.shape, dtype=bool)
        if self.built_in_driver:
            return np.ones(N_ACTIONS, dtype=bool)
        changing = sim.ego_changing_lane()
        return self.upper.action_mask(changing, lane=self.upper.lane if changing else sim.ego_lane(),
                                      unsafe_lanes=self._unsafe_lanes, lane_bounds=sim.ego_lane_bounds())

    def action_masks(self) -> np.ndarray:
        """sb3-contrib's MaskablePPO asks the env for ``action_masks()``: the same as ``action_mask``."""
        return self.action_mask()

    def _reference_action(self, result: AdvanceResult, before: float, after: float) -> MetaAction:
        if result.lane_changes:
            from_lane, to_lane = result.lane_changes[-1]
            return MetaAction.LANE_LEFT if to_lane > from_lane else MetaAction.LANE_RIGHT
        if after - before > REFERENCE_SPEED_CHANGE_MPS:
            return MetaAction.FASTER
        if before - after > REFERENCE_SPEED_CHANGE_MPS:
            return MetaAction.SLOWER
        return MetaAction.IDLE

    def _info(self, executed: MetaAction | None, result: AdvanceResult, step: StepReward | None,
              time_headway: float = float("inf")) -> dict:
        sim = self._simulation()
        c = result.collision
        terms = None if step is None else step.terms
        info = {
            "seed": self.episode_seed,  # the reset seed of this episode (-1: reset without one)
            "time": sim.time,
            "speed": sim.ego_speed(),
            "mean_speed": sim.ego_mean_speed(),  # time average since reset
            "lane": sim.ego_lane(),
            "distance": sim.ego_distance(),
            "time_headway_s": time_headway,  # bumper gap to the leader in its lane over its speed (inf: none)
            "target_lane": sim.target_lane if self.built_in_driver else self.upper.lane,
            "target_speed": self.upper.target_speed,
            "action": -1 if executed is None else int(executed),  # -1: no action yet (reset)
            "action_mask": self.action_mask(),
            "collision": c is not None,
            "collision_partner": c.partner if c else "",  # always a str: vector envs stack infos by type
            "collision_type": c.kind if c else "",
            "arrived": result.arrived,
            "stranded": result.stranded,  # a network's: at the end of a lane off its route (a merge, exit missed)
            "lane_changes": len(result.lane_changes),
            "normalised_reward": 0.0 if step is None else step.normalised,
            "arrival_bonus": 0.0 if step is None else step.arrival_bonus,
            "shaping": 0.0 if step is None else step.shaping,  # the training-only terms (0 with the paper's)
            "reward_terms": {  # zeros at reset, so that every info has the same keys and types
                "collision": 0.0 if terms is None else terms.collision,
                "speed": 0.0 if terms is None else terms.speed,
                "lane": 0.0 if terms is None else terms.lane,
            },
        }
        if sim.safety is not None and not sim.safety.forced_braking_only:
            info["safety"] = sim.safety.record.as_dict()  # since reset
        return info


def make_registered(**kwargs: Any) -> gym.Wrapper:
    """gym.make's entry point: the env in a TimeLimit of its own episode length, so that
    ``env.spec.max_episode_steps`` is right whatever ``simulation.episode_s`` is (the env truncates
    there itself; a fixed limit in the registration would cut longer episodes silently)."""
    env = HighwaySumoEnv(**kwargs)
    return ConfiguredTimeLimit(env, env.config.simulation.max_policy_steps)


class ConfiguredTimeLimit(gym.wrappers.TimeLimit):
    """Gymnasium's TimeLimit at the env's own episode length as it is at each reset, so that a
    ``configure({"simulation": {"episode_s": ...}})`` moves it too."""

    def reset(self, **kwargs):
        steps = self.env.unwrapped.config.simulation.max_policy_steps
        if steps != self._max_episode_steps:
            self._max_episode_steps, self._cached_spec = steps, None  # the spec says the new limit too
        return super().reset(**kwargs)
