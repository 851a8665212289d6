"""One whole episode of a policy (any ``policy(obs, info) -> action``) and its summary row (env/metrics.py),
and the episodes of many seeds in one simulation."""

from __future__ import annotations

from pathlib import Path
from typing import Iterable, Iterator

from highway_sumo.env.actions import Policy
from highway_sumo.config import EnvConfig
from highway_sumo.env.highway_env import HighwaySumoEnv
from highway_sumo.env.metrics import summarise_episode


def run_episode(env: HighwaySumoEnv, policy: Policy, seed: int) -> tuple[dict, list[dict]]:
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


def drive(config: EnvConfig | str | Path | None, policy: Policy, seeds: Iterable[int], fcd: str | Path | None = None,
          overrides: dict | None = None, **env_options) -> Iterator[tuple[dict, list[dict]]]:
    """The episodes of ``seeds`` in order, in one simulation of ``config`` (with ``overrides``, the policy's
    needs of the env, and ``fcd`` its FCD file pattern), each as :func:`run_episode` gives it. The
    simulation closes when the episodes run out or the caller stops early (``contextlib.closing``)."""
    env = HighwaySumoEnv(config, fcd_output=fcd, **(overrides or {}), **env_options)
    try:
        for seed in seeds:
            yield run_episode(env, policy, seed)
    finally:
        env.close()
