"""Soak: many resets in one process, and what they cost in memory and file descriptors.

A long training run resets its environment tens of thousands of times; a leak of a few KiB per
reset, or one descriptor, ends such a run. For each backend this resets one HighwaySumo env
``--resets`` times (a few steps each, so that every episode is a real one) in a process of its
own, and prints the resident memory and the open descriptors after every ``--every`` resets, and
the growth per 1,000 resets after the first block (the first block warms caches and allocators).

    python scripts/bench/soak.py [--resets 3000] [--every 500] [--backends libsumo traci]

Last measured (2-core AMD EPYC, 3,000 resets): libsumo +1.3 MiB per 1,000 resets, descriptors flat;
traci flat.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
from pathlib import Path


def rss_mib() -> float:
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024
    return float("nan")


def open_descriptors() -> int:
    return len(os.listdir("/proc/self/fd"))


def soak(backend: str, resets: int, every: int, steps: int) -> list[dict]:
    """In this process: ``resets`` resets of one env, a row of measures every ``every``."""
    from tqdm import tqdm

    from highway_sumo.env.highway_env import HighwaySumoEnv

    env = HighwaySumoEnv(None, **{"sumo.backend": backend})
    rows = []
    try:
        for k in tqdm(range(1, resets + 1), desc=backend, unit="reset", file=sys.stderr):
            env.reset(seed=k)
            for _ in range(steps):
                env.step(1)  # IDLE
            if k % every == 0:
                rows.append({"backend": backend, "resets": k, "rss_mib": rss_mib(), "fds": open_descriptors()})
    finally:
        env.close()
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--resets", type=int, default=3000)
    parser.add_argument("--every", type=int, default=500)
    parser.add_argument("--steps", type=int, default=2, help="policy steps after each reset")
    parser.add_argument("--backends", nargs="+", default=["libsumo", "traci"], choices=["libsumo", "traci"])
    parser.add_argument("--child", default=None, help=argparse.SUPPRESS)  # one backend, in a fresh process
    args = parser.parse_args()
    if args.resets < 2 * args.every or args.every < 1:
        parser.error("--resets must hold at least two blocks of --every resets")
    if args.child:
        print(json.dumps(soak(args.child, args.resets, args.every, args.steps)))
        return

    import pandas as pd

    rows = []
    for backend in args.backends:  # each in its own process: libsumo holds one simulation per process
        out = subprocess.run([sys.executable, __file__, "--child", backend, "--resets", str(args.resets),
                              "--every", str(args.every), "--steps", str(args.steps)],
                             capture_output=False, stdout=subprocess.PIPE, text=True, check=True)
        rows += json.loads(out.stdout.strip().splitlines()[-1])
    table = pd.DataFrame(rows)
    print(table.to_string(index=False, float_format=lambda x: f"{x:.1f}"))
    print()
    for backend, part in table.groupby("backend", sort=False):
        first, last = part.iloc[0], part.iloc[-1]
        per_1000 = 1000 / (last["resets"] - first["resets"])
        print(f"{backend}: {(last['rss_mib'] - first['rss_mib']) * per_1000:+.2f} MiB and "
              f"{(last['fds'] - first['fds']) * per_1000:+.1f} descriptors per 1,000 resets "
              f"(from reset {first['resets']} to {last['resets']})")


if __name__ == "__main__":
    main()
