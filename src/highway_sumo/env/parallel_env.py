"""Several learned cars at once on the ring road: a PettingZoo ``ParallelEnv`` (``highway_sumo.parallel_env``).

Mixed autonomy as Flow poses it: of the ring's cars (configs/env/ring.yaml), ``controlled_vehicles``
are agents, the ego (agent ``ego``) and ``controlled_vehicles - 1`` of the traffic's cars spread evenly
round the ring (``traffic.controlled_vehicles``, sim/ring_traffic.py); the rest keep the ring's human
model. Every agent has the single-agent env's observation and action spaces (the same objects), its own
target speed and action mask, its own reward and termination, and an info with the keys of the episode
metric table (env/metrics.py):

- the ego is the single-agent env (env/highway_env.py) itself, stepped as ever, so that the config,
  seeds and FCD output are its own;
- every other agent sees the road as the ego would from its seat (the vehicle table re-centred on it,
  sim/road/ring.py's frame), is rewarded by the same :class:`Reward` from its own speed, and drives by
  the ego's lower level and ACC toward the meta-actions' target speed;
- an agent that collides terminates and leaves, and the others go on; its car stays on the ring, driven
  by its last target. The ego colliding ends the simulation's episode, so then every agent leaves (the
  others truncated); at ``simulation.episode_s`` all are truncated.

The ring only: on the straight highway and the networks SUMO's cars are not ours to drive (left for the
multi-ego simulation, docs/architecture.md).
"""

from __future__ import annotations

import numbers
import warnings
from dataclasses import replace
from typing import Any

import numpy as np
from gymnasium import spaces
from pettingzoo import ParallelEnv

from highway_sumo.env.actions import N_ACTIONS, MetaAction, UpperLevel, action_index
from highway_sumo.env.highway_env import HighwaySumoEnv
from highway_sumo.env.reward import Reward, needs_rear_braking, needs_safety_measures
from highway_sumo.errors import ConfigError
from highway_sumo.sim.road.ring import centred
from highway_sumo.sim.vehicle_table import VehicleTable
from highway_sumo.sim.sumo_files import EGO_ID


def seen_from(table: VehicleTable, vid: str, ring_length: float) -> VehicleTable:
    """The vehicle table as ``vid`` sees the ring: its row first, everyone within half a ring of it."""
    row = table.ids.index(vid)
    order = [row] + [k for k in range(len(table.ids)) if k != row]
    x = centred(table.x[order], table.x[row], table.x[row], ring_length)
    return replace(table, ids=[table.ids[k] for k in order], x=x, lateral=table.lateral[order], vx=table.vx[order],
                   vy=table.vy[order], lane=table.lane[order])


class RingParallelEnv(ParallelEnv):
    metadata = {"name": "highway_sumo_ring_v0", "render_modes": []}

    def __init__(self, controlled_vehicles: int = 2, config: Any = "ring", fcd_output=None, **overrides: Any):
        """``controlled_vehicles`` agents (the ego among them) on the ring of ``config`` (a shipped name, a
        YAML, a dict or an EnvConfig; default the ring), with ``overrides`` as the single-agent env takes them."""
        if isinstance(controlled_vehicles, bool) or not isinstance(controlled_vehicles, numbers.Integral) \
                or controlled_vehicles < 1:
            raise ConfigError(f"controlled_vehicles={controlled_vehicles!r}: give a whole number of agents >= 1 "
                              "(the ego is one)")
        if "render_mode" in overrides:
            raise ConfigError(f"render_mode={overrides['render_mode']!r}: parallel_env draws nothing; write the "
                              "episode's FCD (fcd_output=) and replay it (highway-sumo replay FILE)")
        traffic = overrides.get("traffic")
        if "traffic.controlled_vehicles" in overrides or \
                (isinstance(traffic, dict) and "controlled_vehicles" in traffic):
            raise ConfigError("traffic.controlled_vehicles is parallel_env's to set, from its controlled_vehicles "
                              "argument (the agents, the ego among them): pass that instead")
        controlled_vehicles = int(controlled_vehicles)
        overrides = {**overrides, "traffic.controlled_vehicles": controlled_vehicles - 1}
        self._env = HighwaySumoEnv(config, fcd_output, **overrides)
        cfg = self.config = self._env.config
        if cfg.road.network != "ring" or cfg.ego.driver != "agent" or cfg.action.type != "meta":
            self._env.close()
            raise ConfigError("parallel_env drives the ring road's cars by meta-actions: it needs road.network ring "
                              f"(here {cfg.road.network}), ego.driver agent (here {cfg.ego.driver}) and action.type "
                              f"meta (here {cfg.action.type}); start from configs/env/ring.yaml")
        if needs_safety_measures(cfg) or needs_rear_braking(cfg):
            self._env.close()
            raise ConfigError("parallel_env: reward.forced_braking_weight and reward.rear_braking_weight need the "
                              "ego's safety measures, which the other agents do not have: set them to 0")
        self.possible_agents = [EGO_ID, *self._env.sim.traffic.controlled]  # the ring's, spread evenly round it
        self.agents: list[str] = []
        self._observation_space = self._env.observation_space
        self._action_space = spaces.Discrete(N_ACTIONS)
        others = self.possible_agents[1:]
        self._upper = {vid: UpperLevel(1, cfg.ego.target_speeds_mps) for vid in others}
        self._reward = {vid: Reward(cfg, 1) for vid in others}
        self._start = dict.fromkeys(others, 0.0)
        self._last_x = dict.fromkeys(others, 0.0)  # each agent's position at the last step, in the ego's frame
        self._distance = dict.fromkeys(others, 0.0)  # driven since reset: the frame's jumps of a ring taken out
        self._steps = 0
        self._reset_once = False  # state() reads a simulation that reset() started

    def observation_space(self, agent: str) -> spaces.Space:
        return self._observation_space

    def action_space(self, agent: str) -> spaces.Space:
        return self._action_space

    def reset(self, seed: int | None = None, options: dict | None = None):
        if options:  # PettingZoo's API test passes some; none is used
            warnings.warn(f"parallel_env.reset: options {sorted(map(str, options))} are not used (the scenario is "
                          "its config)", stacklevel=2)
        obs, info = self._env.reset(seed=seed)
        self.agents = list(self.possible_agents)
        self._steps, self._reset_once = 0, True
        sim = self._env.sim
        table = sim.vehicle_table()
        speed = dict(zip(table.ids, table.vx.tolist()))
        observations, infos = {EGO_ID: obs}, {EGO_ID: info}
        for vid, upper in self._upper.items():
            upper.reset(0, speed[vid])
            self._env.sim.controlled.set_target(vid, upper.target_speed)
            self._reward[vid].reset()
            self._start[vid] = self._last_x[vid] = float(table.x[table.ids.index(vid)])
            self._distance[vid] = 0.0
        for vid in self.agents[1:]:
            observations[vid], infos[vid] = self._observe(vid, table, None, 0.0)
        return observations, infos

    def step(self, actions: dict[str, Any]):
        if not self.agents:
            raise RuntimeError("no agent is left: call reset() first")
        unknown = set(actions) - set(self.agents)
        if unknown:
            raise ValueError(f"actions for agents that are not on the road: {sorted(unknown)} (agents: {self.agents})")
        # every action checked before any is applied: a refused step leaves every car as it was
        indices = {vid: action_index(actions.get(vid, MetaAction.IDLE)) for vid in self.agents}
        executed = {}
        for vid in (a for a in self.agents if a != EGO_ID):
            executed[vid] = self._upper[vid].apply(indices[vid], 0, False)
            self._env.sim.controlled.set_target(vid, self._upper[vid].target_speed)
        ego_action = indices.get(EGO_ID, MetaAction.IDLE)
        obs, reward, terminated, truncated, info = self._env.step(ego_action)
        self._steps += 1
        sim = self._env.sim
        table = sim.vehicle_table()
        observations, rewards, terminations, truncations, infos = {}, {}, {}, {}, {}
        if EGO_ID in self.agents:
            observations[EGO_ID], rewards[EGO_ID], infos[EGO_ID] = obs, reward, info
            terminations[EGO_ID], truncations[EGO_ID] = terminated, truncated
        ended = terminated or truncated  # the simulation's episode is over: every agent leaves
        remaining = self.config.simulation.max_policy_steps - self._steps
        for vid in (a for a in self.agents if a != EGO_ID):
            collided = vid in sim.controlled.collided
            observations[vid], infos[vid] = self._observe(vid, table, executed[vid], remaining, collided)
            rewards[vid] = infos[vid].pop("_reward")
            terminations[vid] = collided
            truncations[vid] = ended and not collided
        self.agents = [a for a in self.agents if not (terminations[a] or truncations[a])]
        return observations, rewards, terminations, truncations, infos

    def close(self) -> None:
        self._env.close()
        self.agents, self._reset_once = [], False

    def render(self) -> None:
        raise NotImplementedError("parallel_env draws nothing; write the episode's FCD (fcd_output=) and replay it "
                                  "(highway-sumo replay FILE)")

    def state(self) -> np.ndarray:
        """Every car's position round the ring and speed, the ego first, then SUMO's order (a centralised
        critic's view)."""
        if self._env.sim is None:
            raise RuntimeError("parallel_env.state(): the env is closed")
        if not self._reset_once:
            raise RuntimeError("parallel_env.state(): call reset() first")
        table = self._env.sim.vehicle_table()
        return np.stack([table.x % self.config.road.length_m, table.vx]).astype(np.float32)

    def _observe(self, vid: str, table: VehicleTable, executed, remaining: float, collided: bool = False):
        """``vid``'s observation and info (with its reward under ``_reward`` after a step)."""
        length = self.config.road.length_m
        seen = seen_from(table, vid, length)
        moved = centred(float(seen.x[0]), self._last_x[vid], 0.0, length)
        self._last_x[vid], self._distance[vid] = float(seen.x[0]), self._distance[vid] + moved
        upper = self._upper[vid]
        obs = self._env.observer.observe(seen, self._start[vid], upper.speed_index)
        elapsed = self._steps * self.config.simulation.policy_period_s
        partner = self._env.sim.controlled.collided.get(vid, ("", ""))  # (partner, SUMO's type) of its collision
        info = {"seed": self._env.episode_seed, "speed": float(seen.vx[0]), "lane": 0,
                "mean_speed": self._distance[vid] / elapsed if elapsed else float(seen.vx[0]),  # since reset
                "target_speed": upper.target_speed, "distance": self._distance[vid],
                "action": -1 if executed is None else int(executed), "collision": collided,
                **dict(zip(("collision_partner", "collision_type"), partner)),
                "arrived": False, "stranded": False, "lane_changes": 0,  # the ring has one lane and no end
                "normalised_reward": 0.0, "shaping": 0.0,
                "action_mask": upper.action_mask(False, lane=0, lane_bounds=(0, 0))}
        if executed is not None:
            step = self._reward[vid].step(collided, float(seen.vx[0]), 0, seen, False, False, None, False, int(remaining))
            info.update(normalised_reward=step.normalised, shaping=step.shaping, _reward=step.reward)
        return obs, info
