"""Wall time of one evaluation driven by 1 and by N worker processes, side by side, and the speed-up.

The two take turns round by round (a busy machine slows both alike) and their tables are compared:
the same episodes with any number of workers, or the script exits 1.

    python scripts/bench_rollout.py [--policy reference] [--episodes 50] [--workers 2] [--rounds 1]
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

import pandas as pd

from highway_sumo.evaluation.evaluate import evaluate
from highway_sumo.machine import machine_description


def timed(policy: str, episodes: int, workers: int, out: Path, overrides: dict) -> tuple[float, pd.DataFrame]:
    start = time.perf_counter()
    _, folder = evaluate(policy, episodes=episodes, out_dir=out, workers=workers, env_overrides=overrides)
    return time.perf_counter() - start, pd.read_csv(folder / "episodes.csv")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--policy", default="reference")
    parser.add_argument("--episodes", type=int, default=50)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--rounds", type=int, default=1)
    parser.add_argument("--episode-s", type=float, default=None, help="shorter episodes (simulation.episode_s)")
    args = parser.parse_args()
    overrides = {} if args.episode_s is None else {"simulation.episode_s": args.episode_s}
    times: dict[int, list[float]] = {1: [], args.workers: []}
    with tempfile.TemporaryDirectory() as tmp:
        for r in range(args.rounds):
            tables = {}
            for workers in times:
                elapsed, tables[workers] = timed(args.policy, args.episodes, workers, Path(tmp) / f"{workers}_{r}",
                                                 overrides)
                times[workers].append(elapsed)
            if not tables[1].drop(columns="wall_s", errors="ignore").equals(
                    tables[args.workers].drop(columns="wall_s", errors="ignore")):
                sys.exit(f"{args.workers} workers drove other episodes than 1: the rollout is not deterministic")
    one, many = min(times[1]), min(times[args.workers])
    print(pd.DataFrame([{"policy": args.policy, "episodes": args.episodes, "1 worker s": one,
                         f"{args.workers} workers s": many, "speed-up": one / many}]).to_string(index=False))
    print(f"the same episodes.csv with 1 and {args.workers} workers; {machine_description()}")


if __name__ == "__main__":
    main()
