"""Epsilon schedules (rl-agents' exponential by default, torchrl's linear as an option) and masking."""

import math

import pytest
import torch
from tensordict import TensorDict
from torchrl.data import Categorical

from highway_sumo.agents.dqn import ExponentialEGreedy, build_actor, build_exploration
from highway_sumo.config import AgentConfig

SPEC = Categorical(5, dtype=torch.int64)


def _agent(**dqn) -> AgentConfig:
    return AgentConfig.model_validate({"dqn": dqn})


def test_default_epsilon_is_rl_agents_exponential():
    greedy = build_exploration(_agent(), SPEC)
    assert isinstance(greedy, ExponentialEGreedy) and float(greedy.eps) == pytest.approx(1.0)
    for t in (1000, 5000, 6000):  # cumulated frames
        greedy.step(t - int(greedy.frames_seen))
        assert float(greedy.eps) == pytest.approx(0.05 + 0.95 * math.exp(-t / 6000), abs=1e-6)
    greedy.step(100_000)
    assert float(greedy.eps) == pytest.approx(0.05, abs=1e-6)


def test_linear_epsilon_reaches_its_end_at_the_anneal_frame():
    greedy = build_exploration(_agent(epsilon_schedule="linear"), SPEC)
    greedy.step(3000)
    assert float(greedy.eps) == pytest.approx(1.0 - 0.95 / 2, abs=1e-4)
    greedy.step(3000)
    assert float(greedy.eps) == pytest.approx(0.05, abs=1e-4)


def test_epsilon_state_survives_a_checkpoint():
    greedy = build_exploration(_agent(), SPEC)
    greedy.step(4000)
    other = build_exploration(_agent(), SPEC)
    other.load_state_dict(greedy.state_dict())
    other.step(10)
    greedy.step(10)
    assert float(other.eps) == float(greedy.eps)


def test_masked_actions_are_never_chosen():
    config = _agent(mask_actions=True, epsilon_start=1.0)
    actor = build_actor(config, (6, 5), SPEC)
    greedy = build_exploration(config, SPEC)
    mask = torch.tensor([False, True, False, True, False])  # only IDLE and FASTER mean something
    torch.manual_seed(0)
    for _ in range(50):
        td = TensorDict({"observation": torch.randn(6, 5), "action_mask": mask}, batch_size=[])
        assert int(actor(td.clone())["action"]) in (1, 3)
        assert int(greedy(actor(td))["action"]) in (1, 3)  # epsilon 1: random among the allowed
