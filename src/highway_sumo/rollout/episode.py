"""One whole episode of a policy (any ``policy(obs, info) -> action``) and its summary row (env/metrics.py),
and the episodes of many seeds in one simulation. With ``traffic.controlled_share`` (env/controlled_share.py)
a policy drives that share of the main road's cars too, each from its own observation, before every step of
the ego; the row then says how many cars it drove (``controlled_cars``)."""

from __future__ import annotations

from pathlib import Path
from typing import Iterable, Iterator

from highway_sumo.env.actions import Policy
from highway_sumo.config import EnvConfig
from highway_sumo.env.controlled_share import ControlledShare
from highway_sumo.env.highway_env import HighwaySumoEnv
from highway_sumo.env.metrics import summarise_episode


def run_episode(env: HighwaySumoEnv, policy: Policy, seed: int,
                share: tuple[ControlledShare, Policy] | None = None) -> tuple[dict, list[dict]]:
    """One episode of ``policy`` from ``seed``. A policy that plans (agents/lookahead.py) is first told the
    episode's config and seed through its ``start_episode``. ``share``: the controlled cars and the policy
    that drives them (an instance of its own, so that a policy with a memory keeps the ego's apart)."""
    start = getattr(policy, "start_episode", None)
    if start is not None:
        start(env.config, seed)
    obs, info = env.reset(seed=seed)
    if share is not None:
        share[0].reset()
    rewards, infos = [], [info]
    done = False
    while not done:
        if share is not None:
            cars, drive_car = share
            cars.apply({car: drive_car(o, i) for car, (o, i) in cars.observe().items()})
        obs, reward, terminated, truncated, info = env.step(policy(obs, info))
        rewards.append(reward)
        infos.append(info)
        done = terminated or truncated
    summary = summarise_episode(rewards, infos)
    if share is not None:
        summary["controlled_cars"] = len(share[0].seen)
    return summary, infos


def drive(config: EnvConfig | str | Path | None, policy: Policy, seeds: Iterable[int], fcd: str | Path | None = None,
          overrides: dict | None = None, share_policy: Policy | None = None,
          **env_options) -> Iterator[tuple[dict, list[dict]]]:
    """The episodes of ``seeds`` in order, in one simulation of ``config`` (with ``overrides``, the policy's
    needs of the env, and ``fcd`` its FCD file pattern), each as :func:`run_episode` gives it. With
    ``traffic.controlled_share``, ``share_policy`` (another instance of the policy) drives the share's cars,
    seeing the road as the ego does. The simulation closes when the episodes run out or the caller stops
    early (``contextlib.closing``)."""
    env = HighwaySumoEnv(config, fcd_output=fcd, **(overrides or {}), **env_options)
    try:
        share = None
        if env.config.traffic.controlled_share:
            if share_policy is None:
                raise ValueError("drive: traffic.controlled_share needs a share_policy to drive its cars")
            share = (ControlledShare(env), share_policy)
        for seed in seeds:
            yield run_episode(env, policy, seed, share)
    finally:
        env.close()
