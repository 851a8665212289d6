"""Hashes of what the environment returns (observations, rewards, infos) over short random-action
episodes on a range of configurations: run before and after a restructuring and diff the output
(identical = the environment behaves the same). scripts/guards/fingerprint.sh covers training, evaluation,
FCD and replay on the paper road; this covers the observation types, the reference driver, the
safety options, the networks and the critical scenarios.

    python scripts/guards/env_fingerprint.py [--episodes 8] [--configs paper merge ...] > before.txt
"""

from __future__ import annotations

import argparse
import hashlib
import json

import numpy as np

from highway_sumo.config import load_agent_config, load_config
from highway_sumo.env.highway_env import HighwaySumoEnv
from highway_sumo.env.scenarios import load_scenarios, sample, scenario_config


def configurations() -> dict:
    """name -> (env config, whether the env measures safety)."""
    best = load_agent_config("ddqn_best")[1]
    cases = {
        "paper": load_config(None),
        "ddqn_best": best,
        "reference": load_config(None, ego={"driver": "reference"}),
        "lanes": load_config("lanes"),
        "occupancy_grid": load_config("occupancy_grid"),
        "time_to_collision": load_config("time_to_collision"),
        "idm_safety": load_config(None, ego={"longitudinal_safety": "idm", "lane_change_safety": "mobil_and_ego"}),
        "merge_from_ramp": load_config("merge_from_ramp",
                                       observation={"features": ["presence", "x", "y", "vx", "vy", "lane_end"]}),
        "exit_reference": load_config("exit", ego={"driver": "reference"}),
        # the ring's own start (its warm-up drives the ego too), shortened; two of its cars controlled
        "ring": load_config("ring", simulation={"episode_s": 30.0}, traffic={"warmup_s": 20.0}),
        "ring_controlled": load_config("ring", simulation={"episode_s": 30.0},
                                       traffic={"warmup_s": 20.0, "controlled_vehicles": 2}),
    }
    out = {name: (config, False) for name, config in cases.items()}
    for scenario in load_scenarios():
        out[f"scenario_{scenario.name}"] = (scenario_config(best, sample(scenario, 0)), True)
    return out


def fingerprint(config, measure_safety: bool, episodes: int) -> str:
    digest = hashlib.md5()

    def add(obs, info, reward=None) -> None:
        digest.update(np.ascontiguousarray(obs).tobytes())
        digest.update(json.dumps(info, default=str, sort_keys=True).encode())
        if reward is not None:
            digest.update(repr(reward).encode())

    env = HighwaySumoEnv(config, measure_safety=measure_safety)
    rng = np.random.default_rng(7)
    try:
        for episode in range(episodes):
            add(*env.reset(seed=100 + episode))
            done = False
            while not done:
                obs, reward, terminated, truncated, info = env.step(int(rng.integers(5)))
                add(obs, info, reward)
                done = terminated or truncated
    finally:
        env.close()
    return digest.hexdigest()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=8)
    parser.add_argument("--configs", nargs="+", default=None, help="names to run (default: all)")
    args = parser.parse_args()
    cases = configurations()
    unknown = sorted(set(args.configs or []) - set(cases))
    if unknown:
        parser.error(f"unknown configuration(s) {unknown}; choose from {sorted(cases)}")
    for name, (config, measure_safety) in cases.items():
        if args.configs is None or name in args.configs:
            print(name, fingerprint(config, measure_safety, args.episodes), flush=True)


if __name__ == "__main__":
    main()
