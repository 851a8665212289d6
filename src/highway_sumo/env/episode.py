"""One whole episode of a policy (any ``policy(obs, info) -> action``) and its summary row."""

from __future__ import annotations

from typing import Callable

import numpy as np

from highway_sumo.env.highway_env import HighwaySumoEnv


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
        "stranded": bool(last["stranded"]),  # a network's: at the end of a lane off its route
        "lane_changes": int(np.sum([i["lane_changes"] for i in infos[1:]])),
    }


def run_episode(env: HighwaySumoEnv, policy: Callable[[np.ndarray, dict], int], seed: int) -> tuple[dict, list[dict]]:
    """One episode of ``policy`` from ``seed``. A policy that plans (agents/lookahead.py) is first told the
    episode's config and seed through its ``start_episode``."""
    start = getattr(policy, "start_episode", None)
    if start is not None:
        start(env.config, seed)
    obs, info = env.reset(seed=seed)
    rewards, infos = [], [info]
    done = False
    while not done:
        obs, reward, terminated, truncated, info = env.step(policy(obs, info))
        rewards.append(reward)
        infos.append(info)
        done = terminated or truncated
    return summarise_episode(rewards, infos), infos
