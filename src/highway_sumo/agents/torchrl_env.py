"""The environment as torchrl sees it, the one adapter: HighwaySumo-v0 for collectors that run it in worker
processes, and the ring's learned cars as one environment of batch size [K] (parameter sharing).

Each worker process holds one SUMO (libsumo allows no more). Its episodes are seeded explicitly by
the rules of seeds.py (a :class:`SeedStream` from ``first_seed``, every ``stride``-th seed), so that the
training seeds of a run are known, reproducible, and disjoint from the evaluation seeds by construction.
Every step carries the same info keys (:data:`INFO_KEYS`, :func:`info_tensors`) in either form.

``training.controlled_vehicles: K`` trains one policy from the transitions of K cars of the ring at once
(env/parallel_env.py, :class:`AgentBatchEnv`): the agents are the batch dimension of one environment in one
process, one SUMO, so that every simulated second gives K transitions. The collector, the replay buffer and
the DQN loss see a batched environment as they would a ParallelEnv of K workers; training's metrics.csv has a
row per agent's episode (its ``worker`` column is the agent's index: 0 the ego, then parallel_env's order). An
episode ends for all agents when one of them leaves (a collision): that agent terminates, the others are
truncated (their value is bootstrapped, as at the time limit). PettingZoo's env lets the others go on, but a
batch of one SUMO cannot restart one agent alone.
"""

from __future__ import annotations

from typing import Any, Sequence

import gymnasium as gym
import numpy as np
import torch
from tensordict import TensorDict, TensorDictBase
from torchrl.data import Categorical, Composite, Unbounded
from torchrl.envs import EnvBase, GymWrapper
from torchrl.envs.gym_like import default_info_dict_reader

from highway_sumo.agents.dqn import ACTION_MASK_KEY
from highway_sumo.config import EnvConfig, ScenarioMixConfig
from highway_sumo.errors import ConfigError
from highway_sumo.env.actions import N_ACTIONS
from highway_sumo.env.metrics import NUMERIC
from highway_sumo.env.observation import Observer
from highway_sumo.seeds import training_seed

TORCH_DTYPES = {"float": torch.float32, "int": torch.int64, "bool": torch.bool}
# tensordict key -> (info key, dtype): what a step carries besides the reward, for training's metrics.csv: the
# step's own (the seed, speed, lane, and the meta-action that ran: info "action" becomes "executed_action")
# and every numeric episode metric's info (env/metrics.py), which training aggregates as the table says
INFO_KEYS: dict[str, tuple[str, torch.dtype]] = {
    "seed": ("seed", torch.int64),
    "speed": ("speed", torch.float32),
    "lane": ("lane", torch.int64),
    "executed_action": ("action", torch.int64),
    **{m.info: (m.info, TORCH_DTYPES[m.dtype]) for m in NUMERIC if m.info is not None},
}


def info_tensors(infos: Sequence[dict[str, Any]]) -> dict[str, torch.Tensor]:
    """The :data:`INFO_KEYS` and the action mask of each agent's ``infos``, the agent the first dimension."""
    out = {key: torch.as_tensor([info[source] for info in infos], dtype=dtype)
           for key, (source, dtype) in INFO_KEYS.items()}
    out[ACTION_MASK_KEY] = torch.as_tensor(np.stack([info["action_mask"] for info in infos]), dtype=torch.bool)
    return out


class SeedStream:
    """The episode seeds of one worker: ``first_seed``, ``first_seed + stride``, ..."""

    def __init__(self, first_seed: int, stride: int):
        self.next_seed, self.stride = first_seed, stride

    def take(self) -> int:
        seed, self.next_seed = self.next_seed, self.next_seed + self.stride
        return seed


class InfoReader(default_info_dict_reader):
    """Copies the metrics of ``info`` and its action mask into the tensordict with fixed dtypes."""

    def __init__(self) -> None:
        spec = {k: Unbounded((), dtype=d) for k, (_, d) in INFO_KEYS.items()}
        spec[ACTION_MASK_KEY] = Unbounded((N_ACTIONS,), dtype=torch.bool)
        super().__init__([*INFO_KEYS, ACTION_MASK_KEY], spec=spec)

    def __call__(self, info: dict[str, Any], tensordict):
        for key, value in info_tensors([info]).items():
            tensordict.set(key, value[0])
        return tensordict


class SeededEpisodes(gym.Wrapper):
    """Resets with the seeds of a :class:`SeedStream`; a seed passed to reset is ignored."""

    def __init__(self, env: gym.Env, first_seed: int, stride: int):
        super().__init__(env)
        self.seeds = SeedStream(first_seed, stride)

    def reset(self, *, seed=None, options=None):
        return self.env.reset(seed=self.seeds.take(), options=options)


class AgentBatchEnv(EnvBase):
    """The ring's learned cars (a RingParallelEnv) as one torchrl environment of batch size [K]."""

    def __init__(self, parallel, first_seed: int, stride: int = 1):
        """``parallel``: a RingParallelEnv (env/parallel_env.py), which this env closes."""
        self.parallel = parallel
        self.agent_ids = list(parallel.possible_agents)
        k = len(self.agent_ids)
        super().__init__(batch_size=torch.Size([k]))
        self.is_closed = False  # torchrl's EnvBase starts "closed" (its wrappers open on building): close() closes SUMO
        self.seeds = SeedStream(first_seed, stride)
        shape = parallel.observation_space(self.agent_ids[0]).shape
        self.observation_spec = Composite(
            observation=Unbounded((k, *shape), dtype=torch.float32),
            **{ACTION_MASK_KEY: Unbounded((k, N_ACTIONS), dtype=torch.bool)},
            **{key: Unbounded((k,), dtype=dtype) for key, (_, dtype) in INFO_KEYS.items()},
            shape=(k,))
        self.action_spec = Categorical(N_ACTIONS, shape=(k,), dtype=torch.int64)
        self.reward_spec = Unbounded((k, 1), dtype=torch.float32)
        self.done_spec = Composite(**{key: Categorical(2, (k, 1), dtype=torch.bool)
                                      for key in ("done", "terminated", "truncated")}, shape=(k,))

    def _observation(self, observations: dict, infos: dict) -> dict:
        ids = self.agent_ids
        return {"observation": torch.as_tensor(np.stack([observations[a] for a in ids]), dtype=torch.float32),
                **info_tensors([infos[a] for a in ids])}

    def _reset(self, tensordict: TensorDictBase | None = None, **kwargs) -> TensorDictBase:
        if tensordict is not None and "_reset" in tensordict.keys() and not tensordict["_reset"].all():
            raise RuntimeError("the ring's agents share one simulation: they are reset together, never one alone")
        observations, infos = self.parallel.reset(seed=self.seeds.take())
        done = torch.zeros((len(self.agent_ids), 1), dtype=torch.bool)
        return TensorDict({**self._observation(observations, infos), "done": done, "terminated": done.clone(),
                           "truncated": done.clone()}, batch_size=self.batch_size)

    def _step(self, tensordict: TensorDictBase) -> TensorDictBase:
        actions = tensordict["action"].tolist()
        observations, rewards, terminations, truncations, infos = self.parallel.step(
            dict(zip(self.agent_ids, actions)))
        terminated = torch.tensor([[bool(terminations[a])] for a in self.agent_ids])
        ended = bool(terminated.any()) or any(truncations.values())  # one left: the episode ends for all
        truncated = ~terminated & ended
        return TensorDict({**self._observation(observations, infos),
                           "reward": torch.tensor([[float(rewards[a])] for a in self.agent_ids]),
                           "done": terminated | truncated, "terminated": terminated, "truncated": truncated},
                          batch_size=self.batch_size)

    def _set_seed(self, seed: int | None) -> None:
        pass  # the episodes' seeds are the stream's (``first_seed``); torchrl's seed is not used

    def close(self, *, raise_if_closed: bool = True) -> None:
        self.parallel.close()
        super().close(raise_if_closed=raise_if_closed)


def make_training_env(env_config: dict, run_seed: int, worker: int, workers: int, start_episode: int = 0,
                      scenario_mix: dict | None = None, controlled_vehicles: int = 1):
    """One worker's env (module-level, so that spawned worker processes can pickle it); with a
    ``scenario_mix`` share, some of its episodes are critical scenarios (env/scenario_mix.py); with
    ``controlled_vehicles`` > 1, that many cars of the ring as a batch of agents (:class:`AgentBatchEnv`)."""
    from highway_sumo.env.highway_env import HighwaySumoEnv
    from highway_sumo.env.scenario_mix import ScenarioMix

    config = EnvConfig.model_validate(env_config)
    first_seed = training_seed(run_seed, worker, workers, start_episode)
    if controlled_vehicles > 1:
        from highway_sumo.env.parallel_env import RingParallelEnv

        return AgentBatchEnv(RingParallelEnv(controlled_vehicles, config), first_seed, workers)
    mix = ScenarioMixConfig.model_validate(scenario_mix or {})
    inner = ScenarioMix(config, mix) if mix.share > 0 else HighwaySumoEnv(config)
    env = SeededEpisodes(inner, first_seed, workers)
    wrapped = GymWrapper(env, categorical_action_encoding=True)
    wrapped.set_info_dict_reader(InfoReader())
    return wrapped


def env_spaces(env_config: EnvConfig):
    """The observation shape and the torchrl action spec of an env config (no SUMO started)."""
    if env_config.observation.type != "kinematics" or env_config.action.type != "meta":
        raise ConfigError(f"observation.type {env_config.observation.type} / action.type {env_config.action.type}: "
                          "the DQN trainer learns from kinematics observations and meta-actions; the other types "
                          "are for agents of your own (e.g. Stable-Baselines3 on HighwaySumoEnv)")
    return Observer(env_config).shape, Categorical(N_ACTIONS, dtype=torch.int64)
