"""Policies on the road networks (the merge, the merge from the ramp, the lane drop, the exit): one table.

    python scripts/results/network_table.py --policy reference --policy models/best --episodes 50 \\
        --out docs/results/networks

Each policy drives each network's shipped config (``configs/env/NAME.yaml``) on the held-out test
seeds from 1e9; a trained run keeps its own observation and controller there. Writes
OUT/POLICY/NAME/ (evaluate's tables, reused when there), OUT/networks.csv and OUT/table.md: per
policy and network the collision and stranded rates with their Wilson intervals, the arrivals, and
the mean distance and normalised return with t-intervals over the episodes.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import pandas as pd

from highway_sumo.analysis.tables import markdown
from highway_sumo.evaluation.evaluate import evaluated_episodes
from highway_sumo.evaluation.statistics import t_interval, wilson_interval
from highway_sumo.files import atomic_write_text

NETWORKS = ("merge", "merge_from_ramp", "lane_drop", "exit")


def episodes_of(policy: str, network: str, episodes: int, out: Path) -> pd.DataFrame:
    folder = out / Path(policy).name / network
    return evaluated_episodes(policy, folder, episodes=episodes, env_config=network, progress=True)


def rate(flags: pd.Series) -> str:
    low, high = wilson_interval(int(flags.sum()), len(flags))
    return f"{int(flags.sum())}/{len(flags)} [{low:.2f}, {high:.2f}]"


def mean(values: pd.Series) -> str:
    low, high = t_interval(values.to_numpy())
    return f"{values.mean():.1f} [{low:.1f}, {high:.1f}]"


def row(policy: str, network: str, table: pd.DataFrame) -> dict:
    return {"policy": Path(policy).name, "network": network, "episodes": len(table),
            "collisions": rate(table["collision"]), "stranded": rate(table["stranded"]),
            "arrived": int(table["arrived"].sum()), "distance_m": mean(table["distance"]),
            "normalised_return": mean(table["normalised_return"])}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--policy", action="append", required=True,
                        help="reference, idle, or a run folder (repeatable: one row group each)")
    parser.add_argument("--network", action="append", choices=NETWORKS, help="default: all four")
    parser.add_argument("--episodes", type=int, default=50)
    parser.add_argument("--out", type=Path, required=True)
    args = parser.parse_args()
    rows = [row(policy, network, episodes_of(policy, network, args.episodes, args.out))
            for policy in args.policy for network in (args.network or NETWORKS)]
    table = pd.DataFrame(rows)
    args.out.mkdir(parents=True, exist_ok=True)
    atomic_write_text(args.out / "networks.csv", table.to_csv(index=False))
    atomic_write_text(args.out / "table.md", markdown(table) + "\n")
    print(markdown(table) + "\n")


if __name__ == "__main__":
    main()
