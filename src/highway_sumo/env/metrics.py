"""The episode metrics, declared once: what every metrics file calls them, where in the env's ``info`` each
comes from, its type, and how an episode's steps make one value.

Every table of episodes reads this: the summary row of any policy's episode (rollout/episode.py, then
evaluate's ``episodes.csv``, the scenarios' and model selection's scores), the per-step tensors that the
torchrl env carries (agents/torchrl_env.py) and training's ``metrics.csv`` (training/train.py). A metric
added here reaches all of them; ``tests/env/test_metrics.py`` checks that the env's info holds each.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np


@dataclass(frozen=True)
class EpisodeMetric:
    name: str  # the column in every episode table
    info: str | None  # the info key of each step it comes from (None: the env's reward, or the step count)
    dtype: Literal["float", "int", "bool", "str"]
    aggregation: Literal["sum", "last", "count"]  # over the episode's steps: summed, the last step's, how many
    summarised: bool = False  # evaluate's summary.csv gives its mean with a 95 % interval


EPISODE_METRICS: tuple[EpisodeMetric, ...] = (
    EpisodeMetric("return", None, "float", "sum", summarised=True),  # the env's reward (shaped in training)
    EpisodeMetric("normalised_return", "normalised_reward", "float", "sum", summarised=True),  # eq. (27) alone
    EpisodeMetric("steps", None, "int", "count", summarised=True),
    EpisodeMetric("mean_speed", "mean_speed", "float", "last", summarised=True),  # a time average over every SUMO step
    EpisodeMetric("distance", "distance", "float", "last", summarised=True),
    EpisodeMetric("collision", "collision", "bool", "last", summarised=True),
    EpisodeMetric("collision_partner", "collision_partner", "str", "last"),
    EpisodeMetric("collision_type", "collision_type", "str", "last"),
    EpisodeMetric("arrived", "arrived", "bool", "last"),
    EpisodeMetric("stranded", "stranded", "bool", "last"),  # a network's: at the end of a lane off its route
    EpisodeMetric("lane_changes", "lane_changes", "int", "sum", summarised=True),
)

SUMMARISED = [m.name for m in EPISODE_METRICS if m.summarised]
NUMERIC = tuple(m for m in EPISODE_METRICS if m.dtype != "str")  # what a tensor carries (training)
CAST = {"float": float, "int": int, "bool": bool, "str": lambda value: value}


def summarise_episode(rewards: list[float], infos: list[dict]) -> dict:
    """One episode's metrics from the rewards of its steps and its infos (``infos[0]`` is the reset's)."""
    steps = infos[1:]
    row = {}
    for metric in EPISODE_METRICS:
        if metric.aggregation == "count":
            value = len(steps)
        elif metric.info is None:
            value = np.sum(rewards)  # numpy's pairwise sum: the very floats of every earlier table
        elif metric.aggregation == "sum":
            value = np.sum([info[metric.info] for info in steps])
        else:
            value = infos[-1][metric.info]
        row[metric.name] = CAST[metric.dtype](value)
    return row
