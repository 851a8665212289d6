"""Run whole episodes of a fixed policy and summarise each (``highway-sumo episode``)."""

from __future__ import annotations

from pathlib import Path

import pandas as pd

from highway_sumo.agents.reference import check_fits, fixed_policy
from highway_sumo.config import load_config
from highway_sumo.errors import ArgumentError
from highway_sumo.rollout.episode import drive


def run_episodes(config: str | Path | None, policy: str = "reference", episodes: int = 1, seed: int = 0,
                 fcd_output: str | None = None) -> pd.DataFrame:
    if episodes < 1:
        raise ArgumentError("episodes", episodes, "run at least one episode")
    if seed < 0:
        raise ArgumentError("seed", seed, "a reset seed is an integer >= 0")
    check_fits(policy, load_config(config).road.network)
    act, overrides = fixed_policy(policy, seed)
    seeds = range(seed, seed + episodes)
    played = drive(config, act, seeds, fcd_output, overrides)  # first in zip: run out, it closes its simulation
    return pd.DataFrame([{"policy": policy, "seed": k, **summary} for (summary, _), k in zip(played, seeds)])
