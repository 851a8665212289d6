"""How close each driver came to issue 35's bars, and to the frontier, on the same development seeds.

Every row is a driver's ``episodes.csv`` (random traffic, the same test seeds for all) and, where it was
run, its critical-scenario table (a ``samples.csv`` or ``families.csv``, of one policy or filtered to
``POLICY``). Progress is compared seed by seed (paired t-intervals) with the baseline to beat
(``--baseline``, tuned_reference) and with the frontier's estimate (``--frontier``, the look-ahead planner
on the safety layer). The bars are the confirmatory run's, read on development data: no collision, every
family passed at least as often as each ``--baseline``/``--also`` driver, progress above the baseline's with
a paired interval above 0, lane changes within 1.5 times the baseline's.

    python scripts/results/how_close.py --baseline "tuned_reference=EPISODES[,SCENARIOS]" \\
        --also "reference=EPISODES,SCENARIOS" --frontier "lookahead on the layer=EPISODES,SCENARIOS" \\
        --row "LABEL=EPISODES[,SCENARIOS[,POLICY]]" ... [--out how_close.md]
"""

from __future__ import annotations

import argparse
import sys
from dataclasses import dataclass
from pathlib import Path

import pandas as pd

from highway_sumo.analysis.tables import markdown
from highway_sumo.evaluation.statistics import t_interval
from highway_sumo.files import atomic_write_text

LANE_CHANGE_FACTOR = 1.5  # bar 4 of docs/results/driver/preregistration.md


@dataclass
class Driver:
    label: str
    episodes: pd.DataFrame  # indexed by seed
    families: pd.Series | None  # passed samples by scenario; None: not run
    samples: pd.Series | None  # samples by scenario


def read_driver(spec: str) -> Driver:
    label, _, files = spec.partition("=")
    parts = files.split(",")
    if not label or not parts[0]:
        sys.exit(f"{spec!r}: give LABEL=EPISODES[,SCENARIOS[,POLICY]]")
    episodes = pd.read_csv(parts[0]).set_index("seed")
    families = samples = None
    if len(parts) > 1 and parts[1]:
        table = pd.read_csv(parts[1])
        if len(parts) > 2:
            table = table[table["policy"] == parts[2]]
        if table["policy"].nunique() != 1:
            sys.exit(f"{parts[1]} holds several policies ({', '.join(table['policy'].unique())}): name one")
        if "sample" in table:  # a samples.csv: one row per sample
            families, samples = table.groupby("scenario")["passed"].sum(), table.groupby("scenario").size()
        else:
            families, samples = table.set_index("scenario")["passed"], table.set_index("scenario")["samples"]
    return Driver(label, episodes, families, samples)


def progress_difference(a: Driver, b: Driver) -> pd.Series:
    """``a``'s progress minus ``b``'s, seed by seed on the seeds both drove."""
    seeds = a.episodes.index.intersection(b.episodes.index)
    return a.episodes.loc[seeds, "distance"] - b.episodes.loc[seeds, "distance"]


def paired(a: Driver, b: Driver) -> str:
    diff = progress_difference(a, b)
    if len(diff) < 2:
        return "-"
    low, high = t_interval(diff.to_numpy())
    return f"{diff.mean():+.0f} [{low:+.0f}, {high:+.0f}]"


def bars(driver: Driver, baseline: Driver, others: list[Driver]) -> str:
    """The bars this driver misses on these seeds and samples ("" where it meets them all)."""
    missed = []
    if driver.episodes["collision"].sum():
        missed.append("collisions")
    if driver.families is None:
        missed.append("families: not run")
    else:
        worse = sorted({scenario for other in [baseline, *others] if other.families is not None
                        for scenario, passed in other.families.items() if driver.families.get(scenario, 0) < passed})
        if worse:
            missed.append("families: " + ", ".join(worse))
    low, _ = t_interval(progress_difference(driver, baseline).to_numpy())
    if not low > 0:
        missed.append("progress")
    if driver.episodes["lane_changes"].mean() > LANE_CHANGE_FACTOR * baseline.episodes["lane_changes"].mean():
        missed.append("lane changes")
    return "; ".join(missed) if missed else "all met"


def row(driver: Driver, baseline: Driver, frontier: Driver, others: list[Driver]) -> dict:
    distance = driver.episodes["distance"]
    low, high = t_interval(distance.to_numpy())
    passed = "-" if driver.families is None else f"{int(driver.families.sum())}/{int(driver.samples.sum())}"
    return {"driver": driver.label, "episodes": len(distance),
            "progress (m) [95 %]": f"{distance.mean():.0f} [{low:.0f}, {high:.0f}]",
            f"minus {baseline.label}, paired (m)": "-" if driver is baseline else paired(driver, baseline),
            f"minus {frontier.label}, paired (m)": "-" if driver is frontier else paired(driver, frontier),
            "collisions": f"{int(driver.episodes['collision'].sum())}/{len(distance)}",
            "lane changes": f"{driver.episodes['lane_changes'].mean():.2f}", "samples passed": passed,
            "bars missed": "-" if driver is baseline else bars(driver, baseline, others)}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--baseline", required=True, help="LABEL=EPISODES[,SCENARIOS[,POLICY]]: the driver to beat")
    parser.add_argument("--also", action="append", default=[], help="another baseline every family is held to")
    parser.add_argument("--frontier", required=True,
                        help="LABEL=EPISODES[,SCENARIOS[,POLICY]]: the frontier's estimate")
    parser.add_argument("--row", action="append", default=[], help="LABEL=EPISODES[,SCENARIOS[,POLICY]] (repeatable)")
    parser.add_argument("--out", type=Path, default=None, help="write the table here as markdown too")
    args = parser.parse_args()
    baseline, frontier = read_driver(args.baseline), read_driver(args.frontier)
    others = [read_driver(spec) for spec in args.also]
    drivers = [*others, baseline, frontier, *(read_driver(spec) for spec in args.row)]
    text = markdown(pd.DataFrame([row(d, baseline, frontier, others) for d in drivers])) + "\n"
    if args.out is not None:
        atomic_write_text(args.out, text)
    print(text)


if __name__ == "__main__":
    main()
