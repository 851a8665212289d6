"""A run's trained network as a policy: ``policy(obs, info) -> action``, greedy over the allowed actions.

The network is rebuilt from plain torch (agents/qnets.py) and given the Q-network's weights out of the
saved torchrl actor (agents/dqn.py ``build_actor``: a QValueActor around it); it acts as that actor does,
argmax over the Q-values with the masked actions at the lowest float. Acting needs no torchrl or
tensordict: a rollout worker of a learned policy imports torch alone (~2 s against ~6 s).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import torch

from highway_sumo.agents.qnets import build_qnet
from highway_sumo.env.actions import N_ACTIONS, Policy
from highway_sumo.env.observation import Observer
from highway_sumo.errors import ConfigError
from highway_sumo.training.run_files import RunFolder, RunFolderError

QNET_PREFIX = "module.0.module."  # the Q-network's keys in the state of build_actor's QValueActor


def greedy_policy(run: RunFolder, model: Path | None = None) -> Policy:
    """The run's trained network (``model``, default its model.pt) acting greedily over the allowed actions."""
    agent_config, env_config = run.read_config()
    if env_config.observation.type != "kinematics" or env_config.action.type != "meta":
        raise ConfigError(f"observation.type {env_config.observation.type} / action.type {env_config.action.type}: "
                          "the DQN trainer learns from kinematics observations and meta-actions")
    model = run.model if model is None else model
    state = run.load(model)
    observation_shape = tuple(Observer(env_config).shape)
    try:
        shape = tuple(state["observation_shape"])
        if shape != observation_shape:  # a model.pt of another run's observation
            raise RunFolderError(f"{model} takes observations of shape {shape}, but {run.config} gives "
                                 f"observations of shape {observation_shape}: the network belongs "
                                 "to another observation config")
        qnet = build_qnet(agent_config.network, shape, N_ACTIONS, state.get("members", 1))  # >1: an ensemble
        weights = {key.removeprefix(QNET_PREFIX): value for key, value in state["actor"].items()}
        if len(weights) != len(state["actor"]) or any(not key.startswith(QNET_PREFIX) for key in state["actor"]):
            raise KeyError(f"the actor's keys do not start with {QNET_PREFIX!r}")
        qnet.load_state_dict(weights)
    except (KeyError, TypeError, RuntimeError, AttributeError) as err:  # another network's file, or not ours
        first = str(err).strip().splitlines()[0] if str(err).strip() else type(err).__name__
        raise RunFolderError(f"{model} does not hold the network {run.config} describes: {first}") from None
    qnet.eval()
    masked = agent_config.dqn.mask_actions

    def act(obs: np.ndarray, info: dict) -> int:
        with torch.no_grad():
            values = qnet(torch.as_tensor(obs))
            if masked:  # as torchrl's QValueModule: a masked action's value is the lowest float
                values = torch.where(torch.as_tensor(info["action_mask"]), values, torch.finfo(values.dtype).min)
        return int(torch.argmax(values, dim=-1))

    return act
