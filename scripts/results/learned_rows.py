"""Learned drivers on a benchmark task, paired with its committed baselines (development seeds): one row a run.

    python scripts/results/learned_rows.py --task merge_from_ramp --method ddqn_best=runs/learned/RUN \
        --out docs/results/learned --workers 2

Each run (a run folder, or a Stable-Baselines3 model of train_sb3.py) drives the task's development seeds as
``highway-sumo evaluate --task TASK --policy RUN`` would (into ``--runs``, reused where whole), judged against the
committed reference's episode of each seed, and is paired (analysis/benchmark.py's benchmark_row) with the
committed episodes of tuned_reference and the frontier estimate in ``--baselines``
(docs/results/benchmark/episodes/TASK/, made by benchmark_rows.py), so the frontier planner is not run again. Writes ``OUT/episodes/TASK/METHOD_seedS.csv`` and the rows of ``OUT/development.csv`` (the columns of
methods.csv and the bars' measures; a run's earlier row is replaced).
"""

from __future__ import annotations

import argparse
import json
import shutil
from pathlib import Path

import pandas as pd
import yaml

from highway_sumo.analysis.benchmark import BASELINES, benchmark_row, driver_episodes, resolve_tasks
from highway_sumo.analysis.tables import markdown
from highway_sumo.files import atomic_write_text

KEY = ["task", "method", "training_seed"]


def learned_row(task, method: str, run: Path, own: pd.DataFrame, baselines: dict[str, pd.DataFrame]) -> dict:
    """The methods.csv columns of one run on one task, with what the pre-registered bars read."""
    row = benchmark_row(task, method, own, baselines)
    if run.suffix == ".zip":  # a Stable-Baselines3 model (train_sb3.py): its record beside it
        record = json.loads(run.with_suffix(".json").read_text())
        seed, training_episodes, minutes = record["seed"], float("nan"), record["wall_time_s"] / 60
    else:
        agent = yaml.safe_load((run / "config.yaml").read_text())["agent"]
        metrics = pd.read_csv(run / "metrics.csv")
        seed, training_episodes, minutes = agent["training"]["seed"], len(metrics), metrics["wall_time_s"].iloc[-1] / 60
    tuned = baselines["tuned_reference"]
    return {"task": task.name, "method": method, "training_seed": seed,
            "progress": row["progress"], "paired_vs_tuned": row["vs_tuned"],
            "paired_vs_tuned_low": row["vs_tuned_low"], "paired_vs_tuned_high": row["vs_tuned_high"],
            "judge_pass_rate": row["pass_rate"], "collisions": row["collisions"],
            "share_of_headroom": row["share_of_headroom"], "episodes": row["episodes"], "stranded": row["stranded"],
            "tuned_reference": row["tuned_reference"], "tuned_reference_pass_rate": row["tuned_reference_pass_rate"],
            "frontier": row["frontier"], "lane_changes_per_min": float(own["lane_changes_per_min"].mean()),
            "tuned_lane_changes_per_min": float(tuned["lane_changes_per_min"].mean()),
            "training_episodes": training_episodes, "training_minutes": float(minutes),
            "run": str(run)}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--task", required=True)
    parser.add_argument("--method", action="append", required=True, metavar="NAME=RUN",
                        help="a method's name and its run folder (repeat for several)")
    parser.add_argument("--out", required=True)
    parser.add_argument("--baselines", default="docs/results/benchmark/episodes")
    parser.add_argument("--runs", default="runs/learned_rows")
    parser.add_argument("--workers", type=int, default=2)
    args = parser.parse_args()
    (task_file, task), = resolve_tasks([args.task])
    baselines = {name: pd.read_csv(Path(args.baselines) / task.name / f"{name}.csv") for name in BASELINES}
    seeds = list(baselines["reference"]["seed"])
    out = Path(args.out)
    table_file = out / "development.csv"
    table = pd.read_csv(table_file) if table_file.exists() else pd.DataFrame(columns=KEY)
    for spec in args.method:
        method, _, run = spec.partition("=")
        run = Path(run)
        folder = Path(args.runs) / task.name / f"{method}_{run.name}"
        own = driver_episodes(run, task_file, seeds, folder, args.workers, True, baselines["reference"])
        row = learned_row(task, method, run, own, baselines)
        kept = out / "episodes" / task.name / f"{method}_seed{row['training_seed']}.csv"
        kept.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(folder / "episodes.csv", kept)
        same = (table[KEY].astype(str) == pd.Series({k: str(row[k]) for k in KEY})).all(axis=1) if len(table) else []
        table = pd.concat([table[~pd.Series(same, index=table.index, dtype=bool)], pd.DataFrame([row])],
                          ignore_index=True)
    counts = ["training_seed", "collisions", "stranded", "episodes"]
    table[counts] = table[counts].astype(int)  # an empty table's first concat makes them floats
    atomic_write_text(table_file, table.to_csv(index=False))
    print(markdown(table.drop(columns=["run"]), ".4g"))


if __name__ == "__main__":
    main()
