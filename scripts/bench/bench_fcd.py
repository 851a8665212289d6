"""FCD reading speed on a file of at least a million rows, for the three formats side by side.

Records one long episode (the reference model, 73 vehicles for 700 s at 20 Hz: about 1.02 million
rows) as XML, CSV and Parquet with SUMO's own writers, then times ``read_fcd`` on each and prints
rows per second and the ratios.

    python scripts/bench/bench_fcd.py [--seconds 700] [--vehicles-per-lane 10] [--keep DIR]
"""

from __future__ import annotations

import argparse
import multiprocessing as mp
import tempfile
import time
from pathlib import Path

from highway_sumo.sim.fcd import read_fcd

LONG_ROAD = {"road": {"length_m": 40000.0}}


def record(path: Path, seconds: float, per_lane: int) -> None:
    """One reference episode written to ``path`` (a subprocess: one SUMO per process)."""
    from highway_sumo.env.highway_env import HighwaySumoEnv

    env = HighwaySumoEnv(fcd_output=path, simulation={"episode_s": seconds}, traffic={"placement": "per_lane", "vehicles_per_lane": per_lane},
                         ego={"driver": "reference"}, **LONG_ROAD)
    env.reset(seed=0)
    done = False
    while not done:
        _, _, terminated, truncated, _ = env.step(1)
        done = terminated or truncated
    env.close()


def bench(folder: Path, args: argparse.Namespace) -> None:
    rates = {}
    for fmt in ("xml", "csv", "parquet"):
        path = folder / f"fcd.{fmt}"
        if not path.exists():
            proc = mp.get_context("spawn").Process(target=record, args=(path, args.seconds, args.vehicles_per_lane))
            proc.start()
            proc.join()
        start = time.perf_counter()
        frame = read_fcd(path, require="ego")
        elapsed = time.perf_counter() - start
        rates[fmt] = len(frame) / elapsed
        print(f"{fmt:8s} {len(frame):9d} rows  {path.stat().st_size / 1e6:7.1f} MB  {elapsed:6.2f} s  "
              f"{rates[fmt]:10.0f} rows/s")
    print(f"parquet / xml = {rates['parquet'] / rates['xml']:.1f}x, csv / xml = {rates['csv'] / rates['xml']:.1f}x")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=700.0)
    parser.add_argument("--vehicles-per-lane", type=int, default=24)
    parser.add_argument("--keep", default=None, help="write the files here instead of a temporary folder")
    args = parser.parse_args()
    if args.keep:
        folder = Path(args.keep)
        folder.mkdir(parents=True, exist_ok=True)
        bench(folder, args)
    else:
        with tempfile.TemporaryDirectory(prefix="fcd_bench_") as tmp:  # gone afterwards: files of ~100 MB
            bench(Path(tmp), args)


if __name__ == "__main__":
    main()
