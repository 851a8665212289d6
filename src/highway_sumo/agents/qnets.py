"""Q-networks: a plain MLP (DQN) and the dueling network of the paper (Fig. 4, eq. 17-19).

torchrl's own DuelingMlpDQNet aggregates with the mean (Wang et al.); the paper's eq. (19) uses
the max, so the dueling head is ours and offers both:
    max:  Q = V + (A - max_a A)      (greedy action's Q equals V)
    mean: Q = V + (A - mean_a A)
"""

from __future__ import annotations

import torch
from torch import nn

from highway_sumo.config import NetworkConfig


def _mlp(sizes: list[int]) -> nn.Sequential:
    layers: list[nn.Module] = []
    for a, b in zip(sizes[:-1], sizes[1:]):
        layers += [nn.Linear(a, b), nn.ReLU()]
    return nn.Sequential(*layers)


def dueling_aggregate(value: torch.Tensor, advantage: torch.Tensor, aggregation: str) -> torch.Tensor:
    """Eq. (19) (``max``) or Wang et al.'s mean form; ``value`` is [..., 1], ``advantage`` [..., A]."""
    if aggregation == "max":
        baseline = advantage.max(dim=-1, keepdim=True).values
    elif aggregation == "mean":
        baseline = advantage.mean(dim=-1, keepdim=True)
    else:
        raise ValueError(f"unknown dueling aggregation {aggregation!r}")
    return value + advantage - baseline


class MlpQNet(nn.Module):
    def __init__(self, in_features: int, n_actions: int, cfg: NetworkConfig):
        super().__init__()
        self.body = _mlp([in_features, *cfg.trunk, cfg.stream_units])
        self.head = nn.Linear(cfg.stream_units, n_actions)

    def forward(self, observation: torch.Tensor) -> torch.Tensor:
        return self.head(self.body(observation.flatten(-2)))


class DuelingQNet(nn.Module):
    def __init__(self, in_features: int, n_actions: int, cfg: NetworkConfig):
        super().__init__()
        self.aggregation = cfg.aggregation
        self.trunk = _mlp([in_features, *cfg.trunk])
        width = cfg.trunk[-1] if cfg.trunk else in_features
        self.value = nn.Sequential(_mlp([width, cfg.stream_units]), nn.Linear(cfg.stream_units, 1))
        self.advantage = nn.Sequential(_mlp([width, cfg.stream_units]), nn.Linear(cfg.stream_units, n_actions))

    def forward(self, observation: torch.Tensor) -> torch.Tensor:
        h = self.trunk(observation.flatten(-2))
        return dueling_aggregate(self.value(h), self.advantage(h), self.aggregation)


class MeanQNet(nn.Module):
    """The mean of several networks' Q-values: an ensemble of a run's snapshots (training.validation.ensemble)
    acts greedily on the average, which smooths the errors any one snapshot makes."""

    def __init__(self, members: list[nn.Module]):
        super().__init__()
        self.members = nn.ModuleList(members)

    def forward(self, observation: torch.Tensor) -> torch.Tensor:
        return torch.stack([member(observation) for member in self.members]).mean(0)


def build_qnet(cfg: NetworkConfig, observation_shape: tuple[int, ...], n_actions: int, members: int = 1) -> nn.Module:
    """The Q-network ``cfg`` describes; with ``members`` > 1, that many of them averaged (MeanQNet)."""
    if members > 1:
        return MeanQNet([build_qnet(cfg, observation_shape, n_actions) for _ in range(members)])
    in_features = int(torch.tensor(observation_shape[-2:]).prod())
    return (DuelingQNet if cfg.kind == "dueling" else MlpQNet)(in_features, n_actions, cfg)
