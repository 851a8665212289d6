"""A run's trained network as a policy: ``policy(obs, info) -> action``, greedy over the allowed actions."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import torch
from tensordict import TensorDict

from highway_sumo.agents.dqn import ACTION_MASK_KEY, build_actor
from highway_sumo.agents.reference import Policy
from highway_sumo.agents.torchrl_env import env_spaces
from highway_sumo.training.run_files import RunFolder, RunFolderError


def greedy_policy(run: RunFolder, model: Path | None = None) -> Policy:
    """The run's trained network (``model``, default its model.pt) acting greedily over the allowed actions."""
    agent_config, env_config = run.read_config()
    model = run.model if model is None else model
    state = run.load(model)
    observation_shape, action_spec = env_spaces(env_config)
    try:
        shape = tuple(state["observation_shape"])
        if shape != tuple(observation_shape):  # a model.pt of another run's observation
            raise RunFolderError(f"{model} takes observations of shape {shape}, but {run.config} gives "
                                 f"observations of shape {tuple(observation_shape)}: the network belongs "
                                 "to another observation config")
        actor = build_actor(agent_config, shape, action_spec, members=state.get("members", 1))  # >1: an ensemble
        actor.load_state_dict(state["actor"])
    except (KeyError, TypeError, RuntimeError) as err:  # a model.pt of another network, or not ours at all
        first = str(err).strip().splitlines()[0] if str(err).strip() else type(err).__name__
        raise RunFolderError(f"{model} does not hold the network {run.config} describes: {first}") from None
    actor.eval()

    def act(obs: np.ndarray, info: dict) -> int:
        with torch.no_grad():
            td = actor(TensorDict({"observation": torch.as_tensor(obs),
                                   ACTION_MASK_KEY: torch.as_tensor(info["action_mask"])}, batch_size=[]))
        return int(td["action"])

    return act
