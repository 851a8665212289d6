"""Run whole episodes of a fixed policy and summarise each (``highway-sumo episode``)."""

from __future__ import annotations

from pathlib import Path

import pandas as pd

from highway_sumo.agents.reference import fixed_policy
from highway_sumo.env.episode import run_episode
from highway_sumo.env.highway_env import HighwaySumoEnv
from highway_sumo.errors import ConfigError


def run_episodes(config: str | Path | None, policy: str = "reference", episodes: int = 1, seed: int = 0,
                 fcd_output: str | None = None) -> pd.DataFrame:
    if episodes < 1:
        raise ConfigError(f"--episodes {episodes}: run at least one episode")
    if seed < 0:
        raise ConfigError(f"--seed {seed}: a reset seed is an integer >= 0")
    act, overrides = fixed_policy(policy, seed)
    env = HighwaySumoEnv(config, fcd_output=fcd_output, **overrides)
    rows = []
    try:
        for k in range(episodes):
            summary, _ = run_episode(env, act, seed + k)
            rows.append({"policy": policy, "seed": seed + k, **summary})
    finally:
        env.close()
    return pd.DataFrame(rows)
