"""Wall time of one evaluation (or one critical-scenario run) driven by 1 and by N worker processes, side by
side, and the speed-up.

The two take turns round by round (a busy machine slows both alike) and their tables are compared:
the same episodes (samples and verdicts) with any number of workers, or the script exits 1.

    python scripts/bench/bench_rollout.py [--policy reference] [--episodes 50] [--workers 2] [--rounds 1]
    python scripts/bench/bench_rollout.py --scenarios [--policy reference] [--samples 5] [--family cut_in ...]
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pandas as pd

from highway_sumo.evaluation.scenarios import run_scenarios
from highway_sumo.machine import machine_description


def timed_evaluation(args: argparse.Namespace, workers: int, out: Path) -> tuple[float, pd.DataFrame]:
    """``highway-sumo evaluate`` as a user runs it: a process of its own, so that each side pays its imports
    (torch's ~5 s for a learned policy) as the command does."""
    command = [sys.executable, "-m", "highway_sumo.cli", "evaluate", "--policy", str(args.policy), "--episodes",
               str(args.episodes), "--out", str(out), "--workers", str(workers), "--no-progress"]
    if args.episode_s is not None:
        command += ["--set", f"simulation.episode_s={args.episode_s}"]
    start = time.perf_counter()
    subprocess.run(command, check=True, stdout=subprocess.DEVNULL)
    return time.perf_counter() - start, pd.read_csv(out / "episodes.csv").drop(columns="wall_s", errors="ignore")


def timed_scenarios(args: argparse.Namespace, workers: int, out: Path) -> tuple[float, pd.DataFrame]:
    start = time.perf_counter()
    _, table = run_scenarios([args.policy], args.family, args.samples, out_dir=out, workers=workers)
    return time.perf_counter() - start, table.drop(columns="fcd")  # the FCD paths name the output folder


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--policy", default="reference")
    parser.add_argument("--episodes", type=int, default=50)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--rounds", type=int, default=1)
    parser.add_argument("--episode-s", type=float, default=None, help="shorter episodes (simulation.episode_s)")
    parser.add_argument("--scenarios", action="store_true", help="time highway-sumo scenarios instead of evaluate")
    parser.add_argument("--samples", type=int, default=5, help="with --scenarios: samples of every family")
    parser.add_argument("--family", action="append", default=None, help="with --scenarios: only these (repeatable)")
    args = parser.parse_args()
    timed = timed_scenarios if args.scenarios else timed_evaluation
    times: dict[int, list[float]] = {1: [], args.workers: []}
    with tempfile.TemporaryDirectory() as tmp:
        for r in range(args.rounds):
            tables = {}
            for workers in times:
                elapsed, tables[workers] = timed(args, workers, Path(tmp) / f"{workers}_{r}")
                times[workers].append(elapsed)
            if not tables[1].equals(tables[args.workers]):
                sys.exit(f"{args.workers} workers drove other episodes than 1: the rollout is not deterministic")
    one, many = min(times[1]), min(times[args.workers])
    size = {"samples": len(tables[1])} if args.scenarios else {"episodes": args.episodes}
    table = pd.DataFrame([{"command": "scenarios" if args.scenarios else "evaluate", "policy": args.policy, **size,
                           "1 worker s": one, f"{args.workers} workers s": many, "speed-up": one / many}])
    print(table.to_string(index=False))
    print(f"the same {'samples.csv' if args.scenarios else 'episodes.csv'} with 1 and {args.workers} workers; "
          f"{machine_description()}")


if __name__ == "__main__":
    main()
