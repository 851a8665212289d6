"""The ring's learned cars as one torchrl environment of batch size [K]: parameter sharing.

``training.controlled_vehicles: K`` trains one policy from the transitions of K cars of the ring at once
(env/parallel_env.py): the agents are the batch dimension of one environment in one process, one SUMO,
so that every simulated second gives K transitions. The collector, the replay buffer and the DQN loss
see a batched environment as they would a ParallelEnv of K workers; training's metrics.csv has a row per
agent's episode (its ``worker`` column is the agent's index: 0 the ego, then parallel_env's order).

An episode ends for all agents when one of them leaves (a collision): that agent terminates, the others
are truncated (their value is bootstrapped, as at the time limit). PettingZoo's env lets the others go
on, but a batch of one SUMO cannot restart one agent alone. Every agent's step carries the single-agent
env's info keys (agents/torchrl_env.py's INFO_KEYS), and the episode seeds come from one stream,
``first_seed``, ``first_seed + stride``, ... as SeededEpisodes gives a worker's.
"""

from __future__ import annotations

import numpy as np
import torch
from tensordict import TensorDict, TensorDictBase
from torchrl.data import Categorical, Composite, Unbounded
from torchrl.envs import EnvBase

from highway_sumo.agents.dqn import ACTION_MASK_KEY
from highway_sumo.agents.torchrl_env import INFO_KEYS
from highway_sumo.env.actions import N_ACTIONS


class AgentBatchEnv(EnvBase):
    def __init__(self, parallel, first_seed: int, stride: int = 1):
        """``parallel``: a RingParallelEnv (env/parallel_env.py), which this env closes."""
        self.parallel = parallel
        self.agent_ids = list(parallel.possible_agents)
        k = len(self.agent_ids)
        super().__init__(batch_size=torch.Size([k]))
        self.is_closed = False  # torchrl's EnvBase starts "closed" (its wrappers open on building): close() closes SUMO
        self.next_seed, self.stride = first_seed, stride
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
        out = {"observation": torch.as_tensor(np.stack([observations[a] for a in ids]), dtype=torch.float32),
               ACTION_MASK_KEY: torch.as_tensor(np.stack([infos[a]["action_mask"] for a in ids]), dtype=torch.bool)}
        for key, (source, dtype) in INFO_KEYS.items():
            out[key] = torch.as_tensor([infos[a][source] for a in ids], dtype=dtype)
        return out

    def _reset(self, tensordict: TensorDictBase | None = None, **kwargs) -> TensorDictBase:
        if tensordict is not None and "_reset" in tensordict.keys() and not tensordict["_reset"].all():
            raise RuntimeError("the ring's agents share one simulation: they are reset together, never one alone")
        seed, self.next_seed = self.next_seed, self.next_seed + self.stride
        observations, infos = self.parallel.reset(seed=seed)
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
