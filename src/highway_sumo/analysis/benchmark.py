"""The benchmark (``highway-sumo benchmark``): any driver on every task (config/task.py), judged, and paired on
the same seeds with the task's baselines: ``reference``, ``tuned_reference`` (tuned on that task) and the
frontier estimate.

Every episode runs through ``evaluate --task`` (the rollout layer, as the scorecard's do), so a row is what
``evaluate --task T --policy P`` gives. The frontier estimate of a seed is the best progress that passed the
judge there, of the frontier planner (agents/lookahead.py: a privileged search over sequences of meta-actions,
its depth and horizon in the task file) and of every baseline: a lower bound of the best a driver could do on
that seed. The share of headroom a driver captures is (P - tuned) / (frontier - tuned), of the means over the
seeds.

The baselines' episodes are kept in ``baselines_dir/TASK/KEY/``, KEY a digest of what makes them: the task's
contents (and its env config), the seeds and the code version; a later benchmark of the same seeds reuses them.

With ``ray_address`` every task runs at once in a thread of this process and every chunk of its episodes is a
Ray task (rollout/pool.py), so a cluster takes the whole suite: tasks x drivers x seeds.

Writes into ``out_dir``: ``benchmark.csv`` (one row per task), ``leaderboard.md``, ``benchmark.png`` and each
task's evaluation tables under ``TASK/``.
"""

from __future__ import annotations

import hashlib
import io
import json
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from typing import Sequence

import pandas as pd

from highway_sumo.config.task import TaskConfig, load_task, task_digest, task_names
from highway_sumo.errors import ArgumentError
from highway_sumo.evaluation.evaluate import evaluated_episodes, evaluation_done, judge_baselines_of
from highway_sumo.evaluation.policy import PolicySpec, load_policy
from highway_sumo.evaluation.scorecard import code_version
from highway_sumo.evaluation.statistics import t_interval
from highway_sumo.files import atomic_write_bytes, atomic_write_text, exclusive_folder
from highway_sumo.rollout.pool import cancel_ray_chunks, check_workers, on_ray

BLIND_CONTROLS = ("idle_layer", "timer_layer", "crawl")  # decide nothing from what they see
BASELINES = ("reference", "tuned_reference", "frontier")  # every benchmark row is paired with these
ROW_DRIVERS = (*BLIND_CONTROLS, *BASELINES)  # the rows of docs/results/benchmark/ on every task
FLAT_PCT = 3.0  # a task whose headroom's lower bound is under this share of tuned_reference's progress is flat


def driver_episodes(policy: str | Path, task: str, seeds: Sequence[int], folder: Path, workers: int,
                    progress: bool, reference: pd.DataFrame | None = None) -> pd.DataFrame:
    """``policy``'s judged episodes of ``seeds`` on ``task``: those evaluated into ``folder`` earlier where they
    are whole there and of the same seeds, else evaluated now (judged against ``reference``, the reference's
    episodes of the same seeds, where given)."""
    seeds = list(seeds)
    baselines = None if reference is None else judge_baselines_of(reference, seeds)
    if evaluation_done(folder) and list(pd.read_csv(folder / "episodes.csv")["seed"]) != seeds:
        (folder / "evaluation.json").unlink()  # an older evaluation of other seeds: evaluated again
    return evaluated_episodes(policy, folder, task=task, seeds=seeds, workers=workers, progress=progress,
                              judge_baselines=baselines)


def baselines_folder(root: Path, task: TaskConfig, seeds: Sequence[int]) -> Path:
    """Where ``task``'s baselines on ``seeds`` are kept: keyed by the task's contents, the seeds and the code."""
    key = {"task": task_digest(task), "seeds": list(seeds), "code": code_version()}
    folder = root / task.name / hashlib.sha256(json.dumps(key, sort_keys=True).encode()).hexdigest()[:16]
    folder.mkdir(parents=True, exist_ok=True)
    atomic_write_text(folder / "key.json", json.dumps(key, indent=2) + "\n")
    return folder


def frontier_per_seed(tables: dict[str, pd.DataFrame]) -> pd.Series:
    """Each seed's frontier estimate: the best progress that passed the judge among the frontier planner's and
    every other row's of ``tables`` (driver -> episodes); on a seed where none passed, the planner's."""
    planner = tables["frontier"].set_index("seed")["progress"]
    passed = pd.concat([t.set_index("seed")["progress"].where(t.set_index("seed")["passed"])
                        for t in tables.values()], axis=1)
    return passed.max(axis=1).fillna(planner).reindex(planner.index)


def paired(a: pd.Series, b: pd.Series) -> tuple[float, float, float]:
    """The mean of a - b over the seeds both hold, with its 95 % t-interval."""
    diff = (a - b).dropna().to_numpy(dtype=float)
    low, high = t_interval(diff)
    return float(diff.mean()), low, high


def _by_seed(table: pd.DataFrame) -> pd.Series:
    return table.set_index("seed")["progress"]


def benchmark_row(task: TaskConfig, policy: str, own: pd.DataFrame, baselines: dict[str, pd.DataFrame]) -> dict:
    """One task's row of benchmark.csv: ``own`` (the driver's episodes) paired with the baselines'."""
    frontier = frontier_per_seed(baselines)
    tuned = _by_seed(baselines["tuned_reference"])
    mine = _by_seed(own)
    vs_tuned, vs_tuned_low, vs_tuned_high = paired(mine, tuned)
    vs_frontier, vs_frontier_low, vs_frontier_high = paired(mine, frontier)
    room = float(frontier.mean() - tuned.mean())
    return {"task": task.name, "policy": policy, "progress_unit": task.progress_unit, "episodes": len(own),
            "progress": float(own["progress"].mean()), "pass_rate": float(own["passed"].mean()),
            "collisions": int(own["collision"].sum()), "stranded": int(own["stranded"].sum()),
            "tuned_reference": float(tuned.mean()),
            "tuned_reference_pass_rate": float(baselines["tuned_reference"]["passed"].mean()),
            "frontier": float(frontier.mean()),
            "vs_tuned": vs_tuned, "vs_tuned_low": vs_tuned_low, "vs_tuned_high": vs_tuned_high,
            "vs_frontier": vs_frontier, "vs_frontier_low": vs_frontier_low, "vs_frontier_high": vs_frontier_high,
            "share_of_headroom": (float(mine.mean() - tuned.mean()) / room) if room > 0 else float("nan")}


def headroom_row(task: TaskConfig, tables: dict[str, pd.DataFrame]) -> dict:
    """The frontier estimate minus the better of tuned_reference and the best blind control that passes the judge
    as often as tuned_reference (by mean progress), paired on the seeds the frontier planner drove, as a share of
    tuned_reference's progress there (positive: the frontier is better)."""
    seeds = set(tables["frontier"]["seed"])  # the planner may have driven fewer seeds (it is slow): paired on those
    tables = {name: table[table["seed"].isin(seeds)] for name, table in tables.items()}
    tuned = tables["tuned_reference"]
    rivals = ["tuned_reference"] + [b for b in BLIND_CONTROLS if b in tables
                                    and tables[b]["passed"].mean() >= tuned["passed"].mean()]
    best = max(rivals, key=lambda name: tables[name]["progress"].mean())
    frontier = frontier_per_seed(tables)
    scale = float(tuned["progress"].mean())
    diff, low, high = paired(frontier, _by_seed(tables[best]))
    return {"task": task.name, "progress_unit": task.progress_unit, "episodes": len(tuned),
            "tuned_reference": scale, "best_rival": best, "best_rival_progress": float(tables[best]["progress"].mean()),
            "planner": float(tables["frontier"]["progress"].mean()),
            "planner_pass_rate": float(tables["frontier"]["passed"].mean()), "frontier": float(frontier.mean()),
            "headroom": diff, "headroom_pct": 100 * diff / scale, "headroom_pct_low": 100 * low / scale,
            "headroom_pct_high": 100 * high / scale, "flat": bool(100 * low / scale < FLAT_PCT)}


def resolve_tasks(tasks: Sequence[str] | None) -> list[tuple[str, TaskConfig]]:
    """The tasks asked for (default: every shipped one) as given (a name or a file) and loaded, each checked
    before any episode."""
    names = [str(t) for t in tasks] if tasks else task_names()
    loaded = [(name, load_task(name)) for name in names]
    if len({task.name for _, task in loaded}) != len(loaded):
        raise ArgumentError("tasks", " ".join(names), "a task is named twice")
    return loaded


def task_seeds(task: TaskConfig, episodes: int | None, seeds: Sequence[int] | None) -> list[int]:
    if seeds is not None:
        return list(seeds)
    return task.seeds.development_seeds(episodes)


def benchmark(policy: str | Path, tasks: Sequence[str] | None = None, episodes: int | None = None,
              seeds: Sequence[int] | None = None, workers: int = 1, out_dir: str | Path | None = None,
              baselines_dir: str | Path = "runs/benchmark_baselines", progress: bool = False,
              ray_address: str | None = None) -> Path:
    """``policy`` on every task of ``tasks`` (default all), ``episodes`` development seeds of each (default
    the task's count) or the ``seeds`` given, against the task's baselines (computed once into
    ``baselines_dir`` and reused). With ``ray_address`` (``local`` starts a cluster of ``workers`` CPUs here)
    the tasks run at once and every chunk of episodes is a Ray task; the tables are the same. Returns the
    output folder."""
    check_workers(workers)
    if episodes is not None and episodes < 1:
        raise ArgumentError("episodes", episodes, "at least one episode a task")
    if episodes is not None and seeds is not None:
        raise ArgumentError("episodes", episodes, "give --episodes or --seeds, not both")
    spec = PolicySpec.parse(policy)
    loaded = load_policy(spec, act=False)  # a bad policy: said now, before any episode
    resolved = resolve_tasks(tasks)
    seed_lists = {task.name: task_seeds(task, episodes, seeds) for _, task in resolved}  # too many: said now
    out = Path(out_dir) if out_dir else Path("runs") / f"benchmark_{Path(str(policy)).name.removesuffix('.zip')}"

    def task_row(task_file: str, task: TaskConfig) -> dict:
        seed_list = seed_lists[task.name]
        folder = baselines_folder(Path(baselines_dir), task, seed_list)
        reference = driver_episodes("reference", task_file, seed_list, folder / "reference", workers, progress)
        baselines = {"reference": reference,
                     **{name: driver_episodes(name, task_file, seed_list, folder / name, workers, progress,
                                              reference) for name in BASELINES if name != "reference"}}
        own = (baselines[str(policy)] if str(policy) in BASELINES else
               driver_episodes(policy, task_file, seed_list, out / task.name, workers, progress, reference))
        return benchmark_row(task, loaded.name, own, baselines)

    with exclusive_folder(out, "benchmarking"):
        if ray_address is None:
            rows = [task_row(*t) for t in resolved]
        else:  # every task at once, each episode chunk a Ray task: a cluster takes the whole suite
            with on_ray(ray_address, workers), ThreadPoolExecutor(len(resolved)) as threads:
                try:
                    rows = list(threads.map(lambda t: task_row(*t), resolved))
                finally:  # an error or an interrupt: the other tasks' threads stop and the cluster drops their chunks
                    cancel_ray_chunks()
        table = pd.DataFrame(rows)
        atomic_write_text(out / "benchmark.csv", table.to_csv(index=False))
        atomic_write_text(out / "leaderboard.md", leaderboard(table, loaded.name))
        atomic_write_bytes(out / "benchmark.png", picture(table, loaded.name))
    return out


def _cell(value) -> str:
    """Whole metres for a distance, three significant digits otherwise (2124, not 2.12e+03)."""
    if not isinstance(value, float):
        return str(value)
    return f"{value:.0f}" if abs(value) >= 100 else f"{value:.3g}"


def leaderboard(table: pd.DataFrame, name: str) -> str:
    """The benchmark's page: one line a task."""
    shown = table[["task", "progress_unit", "episodes", "progress", "pass_rate", "collisions", "tuned_reference",
                   "frontier", "vs_tuned", "vs_tuned_low", "vs_tuned_high", "share_of_headroom"]]
    lines = ["| " + " | ".join(shown.columns) + " |", "|" + " --- |" * len(shown.columns)]
    lines += ["| " + " | ".join(_cell(v) for v in row) + " |" for row in shown.itertuples(index=False)]
    return (f"# Benchmark: {name}\n\nEach task's development seeds; progress in the task's unit (higher is better); "
            "pass_rate: the random-traffic judge's; vs_tuned: the paired difference from tuned_reference with its "
            "95 % t-interval; frontier: the best judged progress known on each seed (a lower bound); "
            "share_of_headroom: (P - tuned) / (frontier - tuned).\n\n" + "\n".join(lines) + "\n")


def picture(table: pd.DataFrame, name: str) -> bytes:
    """Progress against safety, task by task: the driver, tuned_reference and the frontier, progress as a share
    of tuned_reference's."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4.5))
    colours = plt.get_cmap("tab10")
    for k, row in enumerate(table.itertuples(index=False)):
        colour = colours(k % 10)
        ax.scatter([100 * row.pass_rate], [100 * row.progress / row.tuned_reference], marker="*", s=160,
                   color=colour, label=f"{row.task} ({name})")
        ax.scatter([100 * row.tuned_reference_pass_rate], [100.0], marker="o", color=colour, alpha=0.5)
        ax.scatter([100 * row.tuned_reference_pass_rate], [100 * row.frontier / row.tuned_reference], marker="^",
                   color=colour, alpha=0.5)
    ax.set_xlabel("episodes passing the judge (%)")
    ax.set_ylabel("progress (% of tuned_reference's)")
    ax.set_title(f"{name}: star the driver, circle tuned_reference, triangle the frontier estimate", fontsize=9)
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    buffer = io.BytesIO()
    fig.tight_layout()
    fig.savefig(buffer, format="png", dpi=120)
    plt.close(fig)
    return buffer.getvalue()


def task_list() -> str:
    """``benchmark --list``: every shipped task in one line."""
    lines = []
    for name in task_names():
        task = load_task(name)
        tuned = "tuned" if task.tuned_reference is not None else "not tuned"
        lines.append(f"{name:<16} {task.progress:<12} {task.episode_s:>5.0f} s  {task.seeds.development:>3} dev seeds  "
                     f"tuned_reference {tuned:<9}  {task.description}")
    return "\n".join(lines)

