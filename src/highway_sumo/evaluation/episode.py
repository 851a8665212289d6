"""Run whole episodes of a policy and summarise each."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from highway_sumo.agents.reference import Policy, fixed_policy
from highway_sumo.env.highway_env import HighwaySumoEnv
from highway_sumo.errors import ConfigError


def summarise_episode(rewards: list[float], infos: list[dict]) -> dict:
    last = infos[-1]
    steps = len(infos) - 1  # infos[0] is the reset info
    return {
        "return": float(np.sum(rewards)),
        "normalised_return": float(np.sum([i["normalised_reward"] for i in infos[1:]])),
        "steps": steps,
        "mean_speed": last["mean_speed"],  # time average over every simulation step
        "distance": last["distance"],
        "collision": bool(last["collision"]),
        "collision_partner": last["collision_partner"],
        "collision_type": last["collision_type"],
        "arrived": bool(last["arrived"]),
        "lane_changes": int(np.sum([i["lane_changes"] for i in infos[1:]])),
    }


def run_episode(env: HighwaySumoEnv, policy: Policy, seed: int) -> tuple[dict, list[dict]]:
    obs, info = env.reset(seed=seed)
    rewards, infos = [], [info]
    done = False
    while not done:
        obs, reward, terminated, truncated, info = env.step(policy(obs, info))
        rewards.append(reward)
        infos.append(info)
        done = terminated or truncated
    return summarise_episode(rewards, infos), infos


def run_episodes(config: str | Path | None, policy: str = "reference", episodes: int = 1, seed: int = 0,
                 fcd_output: str | None = None) -> pd.DataFrame:
    if episodes < 1:
        raise ConfigError(f"--episodes {episodes}: run at least one episode")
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
