"""Q-networks: the dueling aggregation of eq. (19) (max) and of Wang et al. (mean)."""

import pytest
import torch

from highway_sumo.agents.qnets import DuelingQNet, MlpQNet, build_qnet, dueling_aggregate
from highway_sumo.config import NetworkConfig

V = torch.tensor([[2.0]])
A = torch.tensor([[1.0, 3.0, -2.0, 0.0, 0.5]])


def test_max_aggregation_is_eq_19():
    q = dueling_aggregate(V, A, "max")
    assert torch.allclose(q, torch.tensor([[0.0, 2.0, -3.0, -1.0, -0.5]]))
    assert q.max() == V.squeeze()  # the greedy action's Q is V
    assert q.argmax() == A.argmax()  # eq. (20)


def test_mean_aggregation_is_wang_et_al():
    q = dueling_aggregate(V, A, "mean")
    assert torch.allclose(q, V + A - A.mean())
    assert torch.allclose(q.mean(), V.squeeze())


@pytest.mark.parametrize("aggregation", ["max", "mean"])
def test_dueling_network_combines_its_streams(aggregation):
    net = DuelingQNet(30, 5, NetworkConfig(kind="dueling", trunk=(8,), stream_units=4, aggregation=aggregation))
    # Make the streams output known constants: zero weights, biases = V and A.
    for stream, bias in ((net.value, V[0]), (net.advantage, A[0])):
        last = stream[-1]
        torch.nn.init.zeros_(last.weight)
        with torch.no_grad():
            last.bias.copy_(bias)
    q = net(torch.randn(3, 6, 5))
    assert q.shape == (3, 5)
    assert torch.allclose(q, dueling_aggregate(V, A, aggregation).expand(3, 5))


def test_builder_picks_the_network_and_flattens_observations():
    assert isinstance(build_qnet(NetworkConfig(kind="mlp"), (6, 5), 5), MlpQNet)
    net = build_qnet(NetworkConfig(kind="dueling", stream_units=128), (6, 5), 5)
    assert isinstance(net, DuelingQNet) and net(torch.zeros(6, 5)).shape == (5,)
    assert net.value[0][0].out_features == 128 and net.advantage[0][0].out_features == 128
