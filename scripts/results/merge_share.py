"""The on-ramp merge with a share of controlled cars against the all-human merge (docs/results/merge_share/).

Every row drives the same test seeds of configs/env/merge.yaml (2400 veh/h on the main road, 400 from the
ramp), the ego by the reference model (IDM + MOBIL: a human car) in every row, and a share of the main
road's cars (``traffic.controlled_share``, env/controlled_share.py) by:

- ``hold``: each holds the grid speed nearest to its own when it is first seen (a cruise control);
- ``crawl``: each steps down the grid to its floor (the negative control: it must not pass);
- ``--learned [LABEL=]RUN``: a trained policy, from each car's own observation (its run's observation and
  speed grid), longitudinal only (its lane meta-actions masked).

The measures are the merge's, from each episode's FCD over the ego's episode (analysis/merge_flow.py):
outflow past the merge, mean speed, the merging cars' speed, stop-and-go and the braking forced on the
human cars; each against the all-human merge of the same seed (paired, with t-intervals), and ``seeds
improved``: seeds with both outflow and mean speed at least the humans' (``improves_merge``).

    python scripts/results/merge_share.py --shares 0.1 0.25 --seeds 20 [--learned best=models/best] \
        [--out docs/results/merge_share]
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

import pandas as pd
from tqdm import tqdm

from highway_sumo.analysis.merge_flow import improves_merge, merge_measures
from highway_sumo.analysis.tables import markdown
from highway_sumo.config import load_config
from highway_sumo.env.actions import MetaAction
from highway_sumo.env.controlled_share import ControlledShare
from highway_sumo.env.highway_env import HighwaySumoEnv
from highway_sumo.evaluation.policy import PolicySpec, load_policy
from highway_sumo.evaluation.statistics import with_t_interval
from highway_sumo.errors import HighwaySumoError
from highway_sumo.files import atomic_write_many, ensure_writable
from highway_sumo.seeds import TEST_SEED_BASE
from highway_sumo.sim.fcd import read_fcd


def hold(obs, info) -> int:
    return MetaAction.IDLE


def crawl(obs, info) -> int:
    return MetaAction.SLOWER


def measure(label: str, config, share: float, act, view, seeds: list[int], work: Path, progress: bool) -> pd.DataFrame:
    """One row's episodes: the ego by the reference model, ``share`` of the main road's cars by ``act``."""
    env = HighwaySumoEnv(config, fcd_output=str(work / "fcd_{seed}.xml"),
                         **{"ego.driver": "reference", "traffic.controlled_share": share,
                            "sumo.fcd_emissions": True})  # every car's fuel in the FCD: fuel per km
    controlled = ControlledShare(env, view) if share else None
    played = []
    try:
        for seed in tqdm(seeds, desc=label, disable=not progress):
            env.reset(seed=seed)
            if controlled is not None:
                controlled.reset()
            done = collided = False
            while not done:
                if controlled is not None:
                    controlled.apply({car: act(o, i) for car, (o, i) in controlled.observe().items()})
                _, _, terminated, truncated, info = env.step(MetaAction.IDLE)  # the reference drives the ego
                done, collided = terminated or truncated, bool(info["collision"])
            played.append((seed, collided, set() if controlled is None else set(controlled.seen)))
    finally:
        env.close()  # the last FCD file is whole once the simulation closes
    rows = []
    for seed, collided, cars in played:
        fcd = work / f"fcd_{seed}.xml"
        rows.append({"driver": label, "share": share, "seed": seed, "ego_collision": collided,
                     **merge_measures(read_fcd(fcd), cars, braking_threshold_mps2=config.idm.b)})
        fcd.unlink()
    return pd.DataFrame(rows)


def summary_table(per_seed: pd.DataFrame) -> pd.DataFrame:
    human = per_seed[per_seed["driver"] == "human"].set_index("seed")
    rows = []
    for (label, share), table in per_seed.groupby(["driver", "share"], sort=False):
        table = table.set_index("seed")
        paired = table.index.intersection(human.index)
        improved = sum(improves_merge(table.loc[s], human.loc[s]) for s in paired)
        rows.append({
            "driver": label, "share": f"{share:g}", "seeds": len(table),
            "ego collisions": int(table["ego_collision"].sum()),
            "controlled cars": f"{table['controlled_cars'].mean():.1f}",
            "outflow (veh/h)": with_t_interval(table["outflow_veh_per_h"].to_numpy(), 0),
            "mean speed (m/s)": with_t_interval(table["mean_speed"].to_numpy(), 2),
            "merge stretch speed (m/s)": with_t_interval(table["merge_mean_speed"].to_numpy(), 2),
            "ramp cars' speed (m/s)": with_t_interval(table["ramp_mean_speed"].to_numpy(), 2),
            "stop-and-go (m/s)": with_t_interval(table["stop_and_go"].to_numpy(), 2),
            "fuel (g/km)": with_t_interval(table["fuel_g_per_km"].to_numpy(), 1),
            "humans braking > b (share)": with_t_interval(table["humans_hard_braking_share"].to_numpy(), 4),
            "outflow - humans'": "-" if label == "human" else with_t_interval(
                (table.loc[paired, "outflow_veh_per_h"] - human.loc[paired, "outflow_veh_per_h"]).to_numpy(), 0),
            "mean speed - humans'": "-" if label == "human" else with_t_interval(
                (table.loc[paired, "mean_speed"] - human.loc[paired, "mean_speed"]).to_numpy(), 2),
            "seeds improved": "-" if label == "human" else f"{improved}/{len(paired)}",
        })
    return pd.DataFrame(rows)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--shares", type=float, nargs="+", default=[0.1], help="controlled shares (default: 0.1)")
    parser.add_argument("--learned", action="append", default=[], metavar="[LABEL=]RUN",
                        help="a run folder (or models/best) whose policy drives the share, a row per share")
    parser.add_argument("--seeds", type=int, default=20, help="test seeds from 1e9 (default: %(default)s)")
    parser.add_argument("--config", default="merge", help="the merge's env config (default: %(default)s)")
    parser.add_argument("--out", default=None, help="write table.md and per_seed.csv here")
    parser.add_argument("--no-progress", action="store_true")
    args = parser.parse_args()
    try:
        run(args)
    except HighwaySumoError as err:  # one line, before any episode where the inputs are at fault
        sys.exit(f"merge_share.py: error: {err}")


def run(args: argparse.Namespace) -> None:
    if args.seeds < 1 or not all(0 < s < 1 for s in args.shares):
        sys.exit("--seeds: at least 1; --shares: each between 0 and 1")
    twice = sorted({s for s in args.shares if args.shares.count(s) > 1})
    if twice:
        sys.exit(f"--shares: {', '.join(f'{s:g}' for s in twice)} named twice (a row each share)")
    if args.out:
        ensure_writable(Path(args.out))  # a file where the folder goes: now, not after every episode
    config = load_config(args.config)
    if config.traffic.source != "flows":
        sys.exit(f"--config {args.config}: a merge's flows are needed (traffic.source flows), "
                 f"not {config.traffic.source}")
    seeds = list(range(TEST_SEED_BASE, TEST_SEED_BASE + args.seeds))
    progress = not args.no_progress
    learned = []
    for spec in args.learned:
        label, _, folder = spec.rpartition("=")
        loaded = load_policy(PolicySpec.parse(folder))
        learned.append((label or loaded.name, loaded))
    labels = [label for label, _ in learned]
    if len(set(labels)) < len(labels) or {"human", "hold", "crawl"} & set(labels):
        sys.exit(f"--learned: the labels {labels} must differ from each other and from human, hold and crawl "
                 "(LABEL=RUN names a row)")
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        tables = [measure("human", config, 0.0, None, None, seeds, work, progress)]
        for share in args.shares:
            tables.append(measure("hold", config, share, hold, None, seeds, work, progress))
            tables.append(measure("crawl", config, share, crawl, None, seeds, work, progress))
            for label, loaded in learned:
                tables.append(measure(label, config, share, loaded.act, loaded.env_config, seeds, work, progress))
    per_seed = pd.concat(tables, ignore_index=True)
    table = markdown(summary_table(per_seed))
    print(table)
    if args.out:
        out = Path(args.out)
        out.mkdir(parents=True, exist_ok=True)
        # both or neither: a kill or a full disk never leaves a table beside another run's rows
        atomic_write_many({out / "per_seed.csv": per_seed.to_csv(index=False).encode(),
                           out / "table.md": (table + "\n").encode()})


if __name__ == "__main__":
    main()
