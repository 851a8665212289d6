"""The ring road's three rows (docs/results/ring/): the all-human ring, one car driven by FollowerStopper,
one learned car; the same test seeds for each, measured from each episode's FCD after the warm-up
(analysis/ring_waves.py), with the ring's space-time picture of the first seed of each.

    python scripts/results/ring_waves.py --learned [LABEL=]runs/ddqn_ring_seed0 ... [--follower-stopper 3.5 4.0] \
        [--shared 3] [--seeds 10] [--out docs/results/ring]
    python scripts/results/ring_waves.py --tune-follower-stopper 3.5 4.0 4.5 5.0 [--seeds 5]   # validation seeds

Tuning (``--tune-follower-stopper``) plays the rule at each desired speed U on the validation seeds, never
the test seeds, and prints the table from which ``follower_stopper.desired_speed_mps`` of
configs/env/ring.yaml was chosen (docs/results/ring/README.md says how). ``--shared K`` adds a row of the
learned policy driving K cars at once (highway_sumo.parallel_env: one shared policy, each car its own
observation), with the same seeds and measures.
"""

from __future__ import annotations

import argparse
import shutil
import sys
import tempfile
from pathlib import Path

import pandas as pd
from tqdm import tqdm

from highway_sumo.agents.reference import fixed_policy
from highway_sumo.analysis.replay import replay
from highway_sumo.analysis.ring_waves import damps_waves
from highway_sumo.analysis.tables import markdown
from highway_sumo.config import load_config
from highway_sumo.evaluation.policy import PolicySpec, load_policy
from highway_sumo.evaluation.statistics import with_t_interval
from highway_sumo.errors import HighwaySumoError
from highway_sumo.files import atomic_write_many, ensure_writable
from highway_sumo.rollout.episode import drive
from highway_sumo.seeds import TEST_SEED_BASE, validation_seeds

FUEL = {"sumo.fcd_emissions": True}  # every car's fuel in the FCD (SUMO's emissions device): fuel per km


def the_ring(config) -> dict:
    """What makes the ring and its humans, which every row must share."""
    data = config.model_dump(mode="json")
    return {key: data[key] for key in ("road", "simulation", "vehicle", "idm", "traffic")}


def measure(label: str, config, act, overrides: dict, seeds: list[int], work: Path, pictures: Path | None,
            progress: bool) -> pd.DataFrame:
    """The ring measures of each seed's episode (from its FCD, after the warm-up); the first seed's ring
    picture copied into ``pictures`` as ``ring_LABEL.png``."""
    # every episode first: an episode's FCD file is whole (and named) once the next one begins
    overrides = {**overrides, **FUEL}
    played = [summary for summary, _ in tqdm(drive(config, act, seeds, work / "fcd_{seed}.xml", overrides),
                                             total=len(seeds), desc=label, disable=not progress)]
    return measure_fcd(label, config.traffic.warmup_s, seeds, [bool(s["collision"]) for s in played], work, pictures)


def measure_shared(label: str, loaded, cars: int, seeds: list[int], work: Path, pictures: Path | None,
                   progress: bool) -> pd.DataFrame:
    """As :func:`measure`, with ``loaded``'s policy driving ``cars`` cars of the ring at once (the ego and
    cars - 1 others, highway_sumo.parallel_env), each from its own observation."""
    import highway_sumo

    env = highway_sumo.parallel_env(cars, config=loaded.env_config, fcd_output=str(work / "fcd_{seed}.xml"), **FUEL)
    collisions = []
    try:
        for seed in tqdm(seeds, desc=label, disable=not progress):
            obs, infos = env.reset(seed=seed)
            collided = False
            while env.agents:
                obs, _, terminated, _, infos = env.step({a: loaded.act(obs[a], infos[a]) for a in env.agents})
                collided |= any(terminated.values())
            collisions.append(collided)
    finally:
        env.close()  # the last FCD file is whole once the simulation closes
    return measure_fcd(label, loaded.env_config.traffic.warmup_s, seeds, collisions, work, pictures)


def measure_fcd(label: str, warmup: float, seeds: list[int], collisions: list[bool], work: Path,
                pictures: Path | None) -> pd.DataFrame:
    """The ring measures of each seed's FCD file in ``work`` (``fcd_SEED.xml``, deleted after), after the
    warm-up; the first seed's ring picture copied into ``pictures`` as ``ring_LABEL.png``."""
    rows = []
    for k, (seed, collided) in enumerate(zip(seeds, collisions)):
        fcd = work / f"fcd_{seed}.xml"
        metrics, folder = replay(fcd, work / f"replay_{seed}", animate=False, from_s=warmup,
                                 title=f"{label}, seed {seed}")
        if pictures is not None and k == 0:
            shutil.copyfile(folder / "ring.png", pictures / f"ring_{label}.png")
        rows.append({"driver": label, "seed": seed, "collision": collided, **metrics["ring"]})
        fcd.unlink()  # ~30 MB an episode
    return pd.DataFrame(rows)


def summary_table(per_seed: pd.DataFrame, human_label: str) -> pd.DataFrame:
    human = per_seed[per_seed["driver"] == human_label].set_index("seed")
    rows = []
    for label, table in per_seed.groupby("driver", sort=False):
        table = table.set_index("seed")
        damped = sum(damps_waves(table.loc[s], human.loc[s]) for s in table.index if s in human.index)
        rows.append({
            "driver": label, "seeds": len(table), "collisions": int(table["collision"].sum()),
            "mean speed (m/s)": with_t_interval(table["mean_speed"].to_numpy(), 2),
            "flow (veh/h)": with_t_interval(table["flow_veh_per_h"].to_numpy(), 0),
            "stop-and-go (m/s)": with_t_interval(table["stop_and_go"].to_numpy(), 2),
            "speed spread (m/s)": with_t_interval(table["speed_spread"].to_numpy(), 2),
            "others braking > 1.5 m/s2 (share)": with_t_interval(table["others_hard_braking_share"].to_numpy(), 3),
            "others' hardest braking (m/s2)": f"{table['others_hardest_braking_mps2'].max():.2f}",
            "fuel (g/km)": with_t_interval(table["fuel_g_per_km"].to_numpy(), 1),
            "seeds damped": f"{damped}/{len(table)}",
        })
    return pd.DataFrame(rows)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--learned", action="append", default=[], metavar="[LABEL=]RUN",
                        help="a run folder trained on the ring (configs/agent/ddqn_ring.yaml), a row each (repeatable)")
    parser.add_argument("--seeds", type=int, default=10, help="test seeds from 1e9 (tuning: validation seeds)")
    parser.add_argument("--out", default=None, help="write the table, the per-seed CSV and the pictures here")
    parser.add_argument("--tune-follower-stopper", type=float, nargs="+", default=None, metavar="U",
                        help="sweep FollowerStopper's desired speed on the validation seeds instead")
    parser.add_argument("--config", default="ring", help="the ring's env config (default: %(default)s)")
    parser.add_argument("--follower-stopper", type=float, nargs="+", default=None, metavar="U",
                        help="FollowerStopper rows at these desired speeds (default: the config's)")
    parser.add_argument("--shared", type=int, default=0, metavar="K",
                        help="with --learned: also a row of each learned policy driving K cars at once")
    parser.add_argument("--no-progress", action="store_true")
    args = parser.parse_args()
    try:
        run(args)
    except HighwaySumoError as err:  # one line, before any episode where the inputs are at fault
        sys.exit(f"ring_waves.py: error: {err}")


def _learned(args: argparse.Namespace, config) -> list:
    """Every --learned run loaded and checked before any episode: (label, loaded policy)."""
    learned = []
    for spec in args.learned:
        label, _, folder = spec.rpartition("=")
        loaded = load_policy(PolicySpec.parse(folder))
        if loaded.env_config is None or the_ring(loaded.env_config) != the_ring(config):
            sys.exit(f"{folder} was trained on another ring than {args.config}: the rows would not compare")
        learned.append((label or "learned", loaded))
    labels = [label for label, _ in learned]
    if len(set(labels)) < len(labels):
        sys.exit(f"--learned: the labels {labels} must differ (LABEL=RUN names a row)")
    return learned


def run(args: argparse.Namespace) -> None:
    if args.seeds < 1:
        sys.exit("--seeds: give at least 1")
    for flag, values in (("--follower-stopper", args.follower_stopper), ("--tune-follower-stopper",
                                                                           args.tune_follower_stopper)):
        twice = sorted({u for u in values or [] if values.count(u) > 1})
        if twice:
            sys.exit(f"{flag}: {', '.join(f'{u:g}' for u in twice)} named twice (a row each desired speed)")
    ring = load_config(args.config)
    if ring.road.network != "ring":
        sys.exit(f"--config {args.config}: its road is {ring.road.network!r}; this table is of the ring road "
                 "(configs/env/ring.yaml)")
    cars = ring.traffic.vehicles + 1  # the ego among them
    if not 0 <= args.shared <= cars:
        sys.exit(f"--shared {args.shared}: from 0 (no such row) to the ring's {cars} cars")
    if args.shared and not args.learned:
        sys.exit("--shared drives a --learned policy's cars: name one")
    learned = _learned(args, ring)
    out = Path(args.out) if args.out else None
    if out is not None:
        ensure_writable(out)
    progress = not args.no_progress
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        if args.tune_follower_stopper:
            seeds = validation_seeds(args.seeds)
            config = load_config(args.config)
            act, overrides = fixed_policy("human", 0)
            tables = [measure("human", config, act, overrides, seeds, work, None, progress)]
            for u in args.tune_follower_stopper:
                act, overrides = fixed_policy("follower_stopper", 0)
                tuned = load_config(args.config, follower_stopper={"desired_speed_mps": u})
                tables.append(measure(f"follower_stopper U={u:g}", tuned, act, overrides, seeds, work, None, progress))
        else:
            seeds = list(range(TEST_SEED_BASE, TEST_SEED_BASE + args.seeds))
            config = load_config(args.config)
            act, overrides = fixed_policy("human", 0)
            tables = [measure("human", config, act, overrides, seeds, work, out, progress)]
            act, overrides = fixed_policy("follower_stopper", 0)
            for u in args.follower_stopper or [config.follower_stopper.desired_speed_mps]:
                tuned = load_config(args.config, follower_stopper={"desired_speed_mps": u})
                tables.append(measure(f"follower_stopper_U{u:g}", tuned, act, overrides, seeds, work, out, progress))
            for label, loaded in learned:
                tables.append(measure(label, loaded.env_config, loaded.act, {}, seeds, work, out, progress))
                if args.shared:
                    tables.append(measure_shared(f"{label}_shared_{args.shared}", loaded, args.shared, seeds, work,
                                                 out, progress))
    per_seed = pd.concat(tables, ignore_index=True)
    table = markdown(summary_table(per_seed, "human"))
    print(table)
    if out is not None:
        # both or neither: a kill or a full disk never leaves a table beside another run's rows
        atomic_write_many({out / "per_seed.csv": per_seed.to_csv(index=False).encode(),
                           out / "table.md": (table + "\n").encode()})


if __name__ == "__main__":
    main()
