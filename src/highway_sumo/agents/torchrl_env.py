"""HighwaySumo-v0 as a torchrl environment, for collectors that run it in worker processes.

Each worker process holds one SUMO (libsumo allows no more). Its episodes are seeded explicitly by
the rules of seeds.py, so that the training seeds of a run are known, reproducible, and disjoint
from the evaluation seeds by construction.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import torch
from torchrl.data import Categorical, Unbounded
from torchrl.envs import GymWrapper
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


class InfoReader(default_info_dict_reader):
    """Copies the metrics of ``info`` and its action mask into the tensordict with fixed dtypes."""

    def __init__(self) -> None:
        spec = {k: Unbounded((), dtype=d) for k, (_, d) in INFO_KEYS.items()}
        spec[ACTION_MASK_KEY] = Unbounded((N_ACTIONS,), dtype=torch.bool)
        super().__init__([*INFO_KEYS, ACTION_MASK_KEY], spec=spec)

    def __call__(self, info: dict[str, Any], tensordict):
        for key, (source, dtype) in INFO_KEYS.items():
            tensordict.set(key, torch.as_tensor(info[source], dtype=dtype))
        tensordict.set(ACTION_MASK_KEY, torch.as_tensor(info["action_mask"], dtype=torch.bool))
        return tensordict


class SeededEpisodes(gym.Wrapper):
    """Resets with ``first_seed``, ``first_seed + stride``, ...; a seed passed to reset is ignored."""

    def __init__(self, env: gym.Env, first_seed: int, stride: int):
        super().__init__(env)
        self.next_seed, self.stride = first_seed, stride

    def reset(self, *, seed=None, options=None):
        seed, self.next_seed = self.next_seed, self.next_seed + self.stride
        return self.env.reset(seed=seed, options=options)


def make_training_env(env_config: dict, run_seed: int, worker: int, workers: int, start_episode: int = 0,
                      scenario_mix: dict | None = None, controlled_vehicles: int = 1):
    """One worker's env (module-level, so that spawned worker processes can pickle it); with a
    ``scenario_mix`` share, some of its episodes are critical scenarios (env/scenario_mix.py); with
    ``controlled_vehicles`` > 1, that many cars of the ring as a batch of agents (agents/agent_batch_env.py)."""
    from highway_sumo.env.highway_env import HighwaySumoEnv
    from highway_sumo.env.scenario_mix import ScenarioMix

    config = EnvConfig.model_validate(env_config)
    first_seed = training_seed(run_seed, worker, workers, start_episode)
    if controlled_vehicles > 1:
        from highway_sumo.agents.agent_batch_env import AgentBatchEnv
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
