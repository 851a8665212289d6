"""The torchrl adapter (agents/torchrl_env.py), in real SUMO: one env's steps and the ring's agents as one env of
batch [K] carry the same info keys, and both take their episode seeds from one stream."""

import pytest
import torch
from torchrl.envs.utils import check_env_specs

from tensordict import TensorDict

from highway_sumo.agents.dqn import ACTION_MASK_KEY
from highway_sumo.agents.torchrl_env import INFO_KEYS, AgentBatchEnv, InfoReader, SeededEpisodes, info_tensors
from highway_sumo.env.actions import MetaAction
from highway_sumo.env.parallel_env import RingParallelEnv

SHORT = {"traffic": {"warmup_s": 60.0}, "simulation": {"episode_s": 20.0}}


@pytest.fixture
def make_batch():
    made = []

    def _make(k=3, **config):
        env = AgentBatchEnv(RingParallelEnv(k, **{**SHORT, **config}), first_seed=7, stride=1)
        made.append(env)
        return env

    yield _make
    for env in made:
        if not env.is_closed:
            env.close()


def test_its_specs_hold_for_reset_and_step(make_batch):
    env = make_batch(3)
    check_env_specs(env)
    td = env.reset()
    assert td.batch_size == torch.Size([3]) and td["observation"].shape[0] == 3
    assert set(INFO_KEYS) <= set(td.keys())  # the metric table's


def test_each_agent_has_its_own_transition_and_the_seeds_are_a_stream(make_batch):
    env = make_batch(3)
    first = env.reset()
    assert first["seed"].tolist() == [7, 7, 7]
    actions = torch.tensor([MetaAction.IDLE, MetaAction.SLOWER, MetaAction.FASTER])
    for _ in range(6):
        td = env.step(first.set("action", actions))["next"]
        first = td
    # car 1 slowed to its grid's floor, car 2 sped up: their own targets and speeds, their own rewards
    assert td["speed"][1] < td["speed"][2]
    assert td["reward"][1, 0] < td["reward"][2, 0]
    assert not td["action_mask"][1, MetaAction.SLOWER] and td["action_mask"][2, MetaAction.SLOWER]
    assert env.reset()["seed"].tolist() == [8, 8, 8]


def test_one_agent_that_collides_ends_the_episode_of_all(make_batch):
    # no ACC: car 1 at the top of the grid runs into the human car ahead of it
    env = make_batch(3, ego={"longitudinal_safety": "none"})
    td = env.reset()
    actions = torch.tensor([MetaAction.IDLE, MetaAction.FASTER, MetaAction.IDLE])
    for _ in range(20):
        td = env.step(td.set("action", actions))["next"]
        if td["done"].any():
            break
    assert td["done"].all()
    assert td["terminated"][:, 0].tolist() == [False, True, False]  # it terminates, the others are cut short
    assert td["truncated"][:, 0].tolist() == [True, False, True]
    assert td["collision"].tolist() == [False, True, False]
    with pytest.raises(RuntimeError, match="reset together"):
        env.reset(td.set("_reset", torch.tensor([[True], [False], [False]])))


def test_one_env_and_a_batch_of_agents_carry_the_same_info_tensors(make_env):
    env = SeededEpisodes(make_env(**{"simulation.episode_s": 3.0, "traffic.vehicles": 4}), first_seed=11, stride=3)
    infos = [env.reset()[1] for _ in range(2)]
    assert [info["seed"] for info in infos] == [11, 14]  # the stream's seeds, whatever reset is given
    single = InfoReader()(infos[0], TensorDict({}, batch_size=[]))
    batch = info_tensors(infos)
    assert set(single.keys()) == set(batch) == {*INFO_KEYS, ACTION_MASK_KEY}
    for key, value in batch.items():
        assert value.shape[0] == 2 and value.dtype == single[key].dtype
        assert torch.equal(single[key], value[0])
