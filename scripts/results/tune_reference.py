"""Tune the reference model's own parameters (IDM + MOBIL for the ego, ``reference_driver``) as hard as the
learner was tuned, on the same development seeds: the ``tuned_reference`` baseline.

    python scripts/results/tune_reference.py --candidates 40 --out docs/results/tuned_reference --write-policy

A random search, seeded, over the ego's IDM (v0, T, s0, a, b) and MOBIL (politeness, a_th, b_safe); the
traffic keeps the paper's parameters. Candidate 0 is the untuned reference. Stage 1 runs every candidate
on the first ``--quick-episodes`` development test seeds (from 1e9, the seeds the learner's ~35 variants
were compared on) and ``--quick-samples`` development samples of every critical family; stage 2 runs the
``--finalists`` fastest that kept every bar on all ``--episodes`` seeds and ``--samples`` samples. The
bars: no collision in random traffic, and every family passed at least as often as the untuned
reference. Of those, the one with the most progress in random traffic wins.

Writes OUT/search.csv (every candidate: its parameters and, per stage, progress, collisions, lane
changes and samples passed per family) and OUT/README.md; with ``--write-policy`` the winner's
parameters to configs/policies/tuned_reference.yaml.

With ``--task NAME`` (a benchmark task, config/task.py) the same search runs on that task's road, traffic and
development seeds, judged by its random-traffic judge instead of the critical families (they are scripted on
the paper highway): the bars are no collision and a judge pass rate at least the untuned reference's; of
those, the most progress (the task's measure) wins. ``--write-policy`` then writes the winner into the task
file's ``tuned_reference`` section.

    python scripts/results/tune_reference.py --task exit --candidates 16 --quick-episodes 10 --finalists 4 \
        --out docs/results/benchmark/tuning/exit --write-policy
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
import pandas as pd
import yaml
from tqdm import tqdm

from highway_sumo.analysis.tables import markdown
from highway_sumo.config import PACKAGED_CONFIGS
from highway_sumo.config.task import load_task, task_env, task_path
from highway_sumo.env.scenarios import load_scenarios, sample
from highway_sumo.files import atomic_write_text
from highway_sumo.rollout.episode import drive
from highway_sumo.rollout.episode_judge import judge_episode, reference_baselines
from highway_sumo.rollout.pool import in_order
from highway_sumo.rollout.runner import competent_baselines
from highway_sumo.rollout.samples import play_sample
from highway_sumo.seeds import held_out_seeds

# The search space: (low, high) drawn uniformly; the traffic's values are inside every range.
SPACE = {
    "desired_speed_mps": (25.0, 40.0),
    "time_headway_s": (0.8, 2.0),
    "min_gap_m": (2.0, 8.0),
    "a_max": (1.5, 6.0),
    "b": (2.0, 6.0),
    "politeness": (0.0, 0.5),
    "a_threshold": (0.0, 0.6),
    "b_safe": (1.0, 4.0),
}
DECIMALS = 2


def draw_candidates(count: int, seed: int) -> list[dict]:
    """Candidate 0 is the untuned reference (every parameter the traffic's); the others random draws."""
    rng = np.random.default_rng(seed)
    candidates = [{}]
    for _ in range(count - 1):
        candidates.append({k: round(float(rng.uniform(lo, hi)), DECIMALS) for k, (lo, hi) in SPACE.items()})
    return candidates


def overrides_of(params: dict) -> dict:
    return {"ego.driver": "reference", "reference_driver": dict(params)}


def _idle(obs, info):
    return 1


def score(args: tuple) -> dict:
    """One candidate on ``episodes`` paper seeds and the samples (with their competent baselines)."""
    index, params, episodes, concretes, baselines = args
    overrides = overrides_of(params)
    paper = pd.DataFrame([summary for summary, _ in drive(None, _idle, held_out_seeds(episodes), overrides=overrides)])
    result = {"candidate": index, "progress_m": float(paper["distance"].mean()),
              "collisions": int(paper["collision"].sum()), "lane_changes": float(paper["lane_changes"].mean())}
    for c in concretes:
        row = play_sample(_idle, c, None, overrides, None, baselines[c.label])
        key = f"passed_{c.name}"
        result[key] = result.get(key, 0) + int(row["passed"])
    return result


def score_on_task(args: tuple) -> dict:
    """One candidate on a task's first ``episodes`` development seeds, every episode judged."""
    index, params, episodes, task_name, baselines = args
    task = load_task(task_name)
    env = task_env(task)
    period = env.simulation.policy_period_s
    played = drive(env, _idle, task.seeds.development_seeds(episodes), overrides=overrides_of(params),
                   measure_safety=True)
    rows = [{**summary, **judge_episode(task, summary, infos, period, baseline)}
            for (summary, infos), baseline in zip(played, baselines)]
    table = pd.DataFrame(rows)
    return {"candidate": index, "progress_m": float(table["progress"].mean()),
            "collisions": int(table["collision"].sum()), "lane_changes": float(table["lane_changes"].mean()),
            "passed_judge": int(table["passed"].sum())}


def run_task_stage(candidates: dict[int, dict], episodes: int, task: str, workers: int, desc: str) -> pd.DataFrame:
    loaded = load_task(task)
    with tqdm(total=episodes, desc="the reference's baselines", leave=False) as bar:
        baselines = reference_baselines(loaded, task_env(loaded), loaded.seeds.development_seeds(episodes), workers,
                                        bar)
    tasks = [((i, p, episodes, task, baselines),) for i, p in candidates.items()]
    with tqdm(total=len(tasks), desc=desc) as bar:
        results = in_order(score_on_task, tasks, workers, bar, [1] * len(tasks))
    return pd.DataFrame(results).sort_values("candidate").reset_index(drop=True)


def write_task_policy(task_name: str, params: dict, note: str) -> Path:
    """The winner into the task file's ``tuned_reference`` section (the rest of the file, comments and all, kept)."""
    path = task_path(task_name)
    text = path.read_text()
    head = text.split("\n# tuned_reference:", 1)[0].split("\ntuned_reference:", 1)[0].rstrip("\n")
    body = yaml.safe_dump({"tuned_reference": dict(params)}, sort_keys=False, default_flow_style=False)
    atomic_write_text(path, f"{head}\n# tuned_reference: {note}\n{body}")
    load_task(path)  # still a valid task
    return path


def run_stage(candidates: dict[int, dict], episodes: int, samples: int, workers: int, desc: str) -> pd.DataFrame:
    concretes = [sample(s, k) for s in load_scenarios() for k in range(samples)]
    with tqdm(total=len(concretes), desc="competent baselines", leave=False) as bar:
        baselines = dict(zip([c.label for c in concretes], competent_baselines(concretes, workers, bar)))
    tasks = [((i, p, episodes, concretes, baselines),) for i, p in candidates.items()]
    with tqdm(total=len(tasks), desc=desc) as bar:
        results = in_order(score, tasks, workers, bar, [1] * len(tasks))
    return pd.DataFrame(results).sort_values("candidate").reset_index(drop=True)


def feasible(table: pd.DataFrame) -> pd.Series:
    """No collision, and every family passed at least as often as the untuned reference (candidate 0)."""
    families = [c for c in table.columns if c.startswith("passed_")]
    untuned = table.set_index("candidate").loc[0, families]
    return (table["collisions"] == 0) & (table[families] >= untuned).all(axis=1)


def search(candidates: dict[int, dict], stage, feasible_of, finalists: int, out: Path,
           untuned_may_win: bool) -> tuple[pd.DataFrame, int]:
    """The two stages: ``stage(candidates, 1)`` on every candidate, ``stage(finalists, 2)`` on the untuned reference
    and the ``finalists`` fastest feasible ones; OUT/search.csv holds both. Returns stage 2's table (with its
    ``winner`` column) and the winner: the fastest feasible of stage 2 (the untuned reference among them only with
    ``untuned_may_win``; it is the winner where none other is feasible)."""
    quick = stage(candidates, 1)
    quick["feasible"] = feasible_of(quick)
    ranked = quick[quick["feasible"] & (quick["candidate"] != 0)].sort_values("progress_m", ascending=False)
    chosen = [0] + list(ranked["candidate"].head(finalists))
    full = stage({i: candidates[i] for i in chosen}, 2)
    full["feasible"] = feasible_of(full)
    params = pd.DataFrame([{"candidate": i, **p} for i, p in candidates.items()])
    table = params.merge(quick.add_prefix("quick_").rename(columns={"quick_candidate": "candidate"}), on="candidate")
    table = table.merge(full.add_prefix("full_").rename(columns={"full_candidate": "candidate"}), on="candidate",
                        how="left")
    atomic_write_text(out / "search.csv", table.to_csv(index=False))
    winners = full[full["feasible"] & (untuned_may_win | (full["candidate"] != 0))]
    winners = winners.sort_values("progress_m", ascending=False)
    winner = int(winners["candidate"].iloc[0]) if len(winners) else 0
    shown = full.copy()
    shown.insert(1, "winner", shown["candidate"] == winner)
    return shown, winner


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--candidates", type=int, default=40)
    parser.add_argument("--seed", type=int, default=0, help="the search's random stream")
    parser.add_argument("--quick-episodes", type=int, default=20)
    parser.add_argument("--quick-samples", type=int, default=5)
    parser.add_argument("--finalists", type=int, default=8)
    parser.add_argument("--episodes", type=int, default=50)
    parser.add_argument("--samples", type=int, default=20)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--out", required=True)
    parser.add_argument("--write-policy", action="store_true",
                        help="write the winner to configs/policies/tuned_reference.yaml (with --task: the task file)")
    parser.add_argument("--task", default=None, help="tune on a benchmark task's development seeds and judge")
    args = parser.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    candidates = dict(enumerate(draw_candidates(args.candidates, args.seed)))
    if args.task:
        tune_on_task(args, candidates, out)
        return
    shown, winner = search(candidates, lambda chosen, stage: run_stage(
        chosen, args.quick_episodes if stage == 1 else args.episodes, args.quick_samples if stage == 1 else args.samples,
        args.workers, f"stage {stage}"), feasible, args.finalists, out, untuned_may_win=False)
    text = (f"# Tuning the reference: {args.candidates} candidates, search seed {args.seed}\n\n"
            f"`python scripts/results/tune_reference.py --candidates {args.candidates} --seed {args.seed} "
            f"--out {args.out}`\n\nStage 2 ({args.episodes} development seeds from 1e9, {args.samples} development "
            f"samples a family):\n\n{markdown(shown, '.2f')}\n\nThe winner, candidate {winner}: "
            f"`{yaml.safe_dump(candidates[winner], default_flow_style=True).strip()}`\n")
    atomic_write_text(out / "README.md", text)
    print(text)
    if args.write_policy:
        path = PACKAGED_CONFIGS / "policies" / "tuned_reference.yaml"
        header = ("# The reference model (IDM + MOBIL) with the ego's own parameters, tuned on the development seeds\n"
                  f"# by scripts/results/tune_reference.py (candidate {winner} of {args.candidates}, search seed {args.seed}; "
                  "docs/results/tuned_reference/).\n# Null keeps the traffic's value. Keys: reference_driver "
                  "in src/highway_sumo/config/env.py.\n")
        atomic_write_text(path, header + yaml.safe_dump({"reference_driver": candidates[winner]}, sort_keys=False))
        print(f"wrote {path}")


def task_feasible(table: pd.DataFrame) -> pd.Series:
    """No collision, and the judge passed at least as often as with the untuned reference (candidate 0)."""
    untuned = int(table.set_index("candidate").loc[0, "passed_judge"])
    return (table["collisions"] == 0) & (table["passed_judge"] >= untuned)


def tune_on_task(args: argparse.Namespace, candidates: dict[int, dict], out: Path) -> None:
    task = load_task(args.task)
    episodes = min(args.episodes, task.seeds.development)
    shown, winner = search(candidates, lambda chosen, stage: run_task_stage(
        chosen, args.quick_episodes if stage == 1 else episodes, args.task, args.workers, f"{task.name}: stage {stage}"),
        task_feasible, args.finalists, out, untuned_may_win=True)
    command = (f"python scripts/results/tune_reference.py --task {args.task} --candidates {args.candidates} "
               f"--seed {args.seed} --quick-episodes {args.quick_episodes} --finalists {args.finalists} "
               f"--episodes {episodes} --out {args.out}")
    text = (f"# Tuning the reference on the task {task.name}: {args.candidates} candidates, search seed {args.seed}\n\n"
            f"`{command}`\n\nStage 1: every candidate on the first {args.quick_episodes} development seeds; stage 2 "
            f"(the untuned reference, candidate 0, and the {args.finalists} fastest feasible) on {episodes}. Feasible: no "
            f"collision, the task's judge passed at least as often as by the untuned reference. progress_m is the "
            f"task's progress ({task.progress}, {task.progress_unit}).\n\n{markdown(shown, '.2f')}\n\n"
            f"The winner, candidate {winner}: `{yaml.safe_dump(candidates[winner], default_flow_style=True).strip()}`"
            + (" (the untuned reference: no candidate beat it within the bars)" if winner == 0 else "") + "\n")
    atomic_write_text(out / "README.md", text)
    print(text)
    if args.write_policy:
        note = (f"candidate {winner} of {args.candidates} (search seed {args.seed}) on the {episodes} development "
                f"seeds, by {command}")
        print(f"wrote {write_task_policy(args.task, candidates[winner], note)}")


if __name__ == "__main__":
    main()
