"""The gradient step: Adam's foreach kernel equals torch's single-tensor loop bit for bit, and the
faster options (``dqn.compile``, ``dqn.fused_adam``) learn the same weights up to float rounding."""

import pytest
import torch
from tensordict import TensorDict
from torchrl.data import Categorical

from highway_sumo.agents.dqn import build_dqn
from highway_sumo.config import AgentConfig

SPEC = Categorical(5, dtype=torch.int64)
SHAPE = (6, 5)


def _transitions(n: int = 256) -> TensorDict:
    g = torch.Generator().manual_seed(1)
    mask = torch.rand(n, 5, generator=g) > 0.3
    mask[:, 1] = True  # IDLE is always allowed
    done = torch.rand(n, 1, generator=g) < 0.1
    return TensorDict({
        "observation": torch.randn(n, *SHAPE, generator=g), "action": torch.randint(0, 5, (n,), generator=g),
        "action_mask": mask, "done": torch.zeros(n, 1, dtype=torch.bool),
        "terminated": torch.zeros(n, 1, dtype=torch.bool),
        "next": {"observation": torch.randn(n, *SHAPE, generator=g), "action_mask": mask.roll(1, 0),
                 "reward": torch.rand(n, 1, generator=g), "done": done, "terminated": done},
    }, batch_size=[n])


def _trained_weights(updates: int = 30, **dqn) -> list[torch.Tensor]:
    """Weights after ``updates`` gradient steps of a ddqn_best-like agent from fixed weights and samples."""
    config = AgentConfig.model_validate({
        "network": {"kind": "dueling", "trunk": [32], "stream_units": 16},
        "dqn": {"double_dqn": True, "mask_actions": True, "batch_size": 32, "hard_update_period": 10, **dqn}})
    torch.manual_seed(0)
    agent = build_dqn(config, SHAPE, SPEC)
    agent.store(_transitions().unsqueeze(0))
    torch.manual_seed(2)  # the sampler's draws
    for _ in range(updates):
        agent.update()
    return [p.detach().clone() for p in agent.loss.parameters()]


def test_foreach_adam_is_torch_default_bit_for_bit(monkeypatch):
    ours = _trained_weights()
    adam = torch.optim.Adam
    monkeypatch.setattr(torch.optim, "Adam", lambda params, lr, **_: adam(params, lr=lr, foreach=False))
    loop = _trained_weights()
    assert all(torch.equal(a, b) for a, b in zip(ours, loop))


@pytest.mark.parametrize("option", ["compile", "fused_adam"])
def test_faster_update_options_learn_the_same_weights(option):
    eager = _trained_weights()
    fast = _trained_weights(**{option: True})
    assert any(not torch.equal(a, b) for a, b in zip(eager, _trained_weights(updates=29)))  # steps do move weights
    for a, b in zip(eager, fast):
        torch.testing.assert_close(a, b, rtol=1e-4, atol=1e-5)


@pytest.mark.parametrize("variant", [
    {}, {"double_dqn": True, "mask_actions": True}, {"loss": "smooth_l1"}, {"n_step": 3},
    {"prioritized_replay": True, "double_dqn": True}, {"target_update": "soft"}, {"network": "mlp"},
])
def test_tensor_loss_is_torchrl_dqnloss_bit_for_bit(variant):
    """agents/dqn_loss.py computes DQNLoss's forward: the same loss, TD errors and gradients, also after
    target copies (every 10 updates here) and on n-step, prioritized and masked samples."""
    variant = dict(variant)
    network = {"kind": variant.pop("network", "dueling"), "trunk": [32], "stream_units": 16}
    config = AgentConfig.model_validate({"network": network, "dqn": {"batch_size": 32, "hard_update_period": 10,
                                                                     **variant}})
    torch.manual_seed(0)
    agent = build_dqn(config, SHAPE, SPEC)
    transitions = _transitions()
    allowed = transitions["action_mask"].gather(1, transitions["action"].unsqueeze(1)).squeeze(1)
    transitions["action"] = torch.where(allowed, transitions["action"], 1)  # a masked agent never takes the others
    transitions["next", "truncated"] = torch.zeros_like(transitions["next", "done"])
    agent.store(transitions.unsqueeze(0))
    parameters = list(agent.loss.parameters())
    for _ in range(25):
        sample = agent.replay.sample()
        reference = sample.clone()
        theirs = agent.loss(reference)["loss"]
        ours, td_error = agent.tensor_loss.terms(*agent.tensor_loss.inputs(sample))
        assert torch.equal(ours, theirs)
        assert torch.equal(td_error, reference["td_error"])
        for a, b in zip(torch.autograd.grad(ours, parameters), torch.autograd.grad(theirs, parameters)):
            assert torch.equal(a, b)
        agent.update()
