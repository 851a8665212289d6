"""Every row of the benchmark's headroom on every task: the blind controls, the reference, the tuned reference and
the frontier planner, each on the task's development seeds, judged; then each task's headroom.

    python scripts/results/benchmark_rows.py --out docs/results/benchmark --workers 2

Each driver runs as ``highway-sumo evaluate --task TASK --policy DRIVER`` would (into ``--runs``, reused where
whole and of the same seeds), judged against the reference's episode of each seed. Writes into OUT:
``episodes/TASK/DRIVER.csv`` (every episode), ``rows.csv`` (one row per task and driver), ``headroom.csv``
(analysis/benchmark.py's headroom_row per task), ``headroom.png`` and ``README.md``'s tables
(``--tables-only``: from the committed episodes, no episode run).
"""

from __future__ import annotations

import argparse
import shutil
from pathlib import Path

import numpy as np
import pandas as pd

from highway_sumo.analysis.benchmark import BLIND_CONTROLS, ROW_DRIVERS, driver_episodes, headroom_row, resolve_tasks
from highway_sumo.analysis.tables import markdown
from highway_sumo.evaluation.statistics import t_interval, wilson_interval
from highway_sumo.files import atomic_write_bytes, atomic_write_text


def row(task, driver: str, episodes: pd.DataFrame) -> dict:
    progress = episodes["progress"].to_numpy(dtype=float)
    low, high = t_interval(progress)
    passed = int(episodes["passed"].sum())
    p_low, p_high = wilson_interval(passed, len(episodes))
    failed = pd.Series([c for cell in episodes["failed_criteria"].astype(object).fillna("") for c in str(cell).split(";")
                        if c])
    return {"task": task.name, "driver": driver, "progress_unit": task.progress_unit, "episodes": len(episodes),
            "progress": float(progress.mean()), "progress_low": low, "progress_high": high,
            "pass_rate": passed / len(episodes), "pass_low": p_low, "pass_high": p_high,
            "collisions": int(episodes["collision"].sum()), "stranded": int(episodes["stranded"].sum()),
            "lane_changes_per_min": float(episodes["lane_changes_per_min"].mean()),
            "short_gap_share": float(episodes["short_gap_share"].mean()),
            "failed_criteria": "; ".join(f"{k} {v}" for k, v in failed.value_counts().items())}


def picture(headroom: pd.DataFrame, rows: pd.DataFrame) -> bytes:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    tasks = list(headroom["task"])
    fig, axes = plt.subplots(1, len(tasks), figsize=(3.2 * len(tasks), 3.8), sharey=False)
    for ax, task in zip(np.atleast_1d(axes), tasks):
        mine = rows[rows["task"] == task].set_index("driver")
        scale = mine.loc["tuned_reference", "progress"]
        for k, (driver, r) in enumerate(mine.iterrows()):
            ax.errorbar([100 * r["pass_rate"]], [100 * r["progress"] / scale],
                        yerr=[[100 * (r["progress"] - r["progress_low"]) / scale],
                              [100 * (r["progress_high"] - r["progress"]) / scale]],
                        fmt="o^sDvP"[k % 6], label=driver, capsize=2)
        h = headroom.set_index("task").loc[task]
        # the estimate against tuned_reference on the seeds the planner drove (the points: every seed of the row)
        ax.axhline(100 * h["frontier"] / h["tuned_reference"], color="k", lw=0.8, ls="--",
                   label="frontier estimate (the planner's seeds)")
        ax.set_title(f"{task}: {h['headroom_pct']:+.1f} % [{h['headroom_pct_low']:+.1f}, {h['headroom_pct_high']:+.1f}]",
                     fontsize=8)
        ax.set_xlabel("episodes passing the judge (%)", fontsize=8)
        ax.grid(alpha=0.3)
    np.atleast_1d(axes)[0].set_ylabel("progress (% of tuned_reference's)")
    np.atleast_1d(axes)[-1].legend(fontsize=6, loc="lower left")
    fig.tight_layout()
    import io

    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=110)
    plt.close(fig)
    return buffer.getvalue()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", required=True)
    parser.add_argument("--tasks", nargs="+", default=None)
    parser.add_argument("--drivers", nargs="+", default=list(ROW_DRIVERS))
    parser.add_argument("--episodes", type=int, default=None, help="default: each task's development seeds")
    parser.add_argument("--frontier-episodes", type=int, default=None, help="the frontier planner on only the first "
                        "N of them (it is slow); the headroom is paired on those (default: all)")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--runs", default="runs/benchmark_rows")
    parser.add_argument("--tables-only", action="store_true")
    args = parser.parse_args()
    out = Path(args.out)
    rows, headroom = [], []
    for task_file, task in resolve_tasks(args.tasks):
        seeds = task.seeds.development_seeds(args.episodes)
        frontier_seeds = seeds[:args.frontier_episodes] if args.frontier_episodes else seeds
        tables = {}
        drivers = ["reference", *[d for d in args.drivers if d != "reference"]]
        for driver in drivers:
            kept = out / "episodes" / task.name / f"{driver}.csv"
            if args.tables_only:
                if not kept.exists():
                    continue
                tables[driver] = pd.read_csv(kept)
            else:
                mine = frontier_seeds if driver == "frontier" else seeds
                reference = tables.get("reference")
                reference = None if reference is None else reference[reference["seed"].isin(mine)]
                tables[driver] = driver_episodes(driver, task_file, mine, Path(args.runs) / task.name / driver,
                                                 args.workers, True, reference)
                kept.parent.mkdir(parents=True, exist_ok=True)
                shutil.copyfile(Path(args.runs) / task.name / driver / "episodes.csv", kept)
            rows.append(row(task, driver, tables[driver]))
        if {"tuned_reference", "frontier"} <= set(tables):
            headroom.append(headroom_row(task, tables))
    rows_table, headroom_table = pd.DataFrame(rows), pd.DataFrame(headroom)
    atomic_write_text(out / "rows.csv", rows_table.to_csv(index=False))
    if len(headroom_table):
        atomic_write_text(out / "headroom.csv", headroom_table.to_csv(index=False))
        atomic_write_bytes(out / "headroom.png", picture(headroom_table, rows_table))
    shown = rows_table.drop(columns=["failed_criteria"])
    print(markdown(shown, ".4g"))
    if len(headroom_table):
        print(markdown(headroom_table, ".4g"))
    print(f"blind controls: {', '.join(BLIND_CONTROLS)}; tables in {out}")


if __name__ == "__main__":
    main()
