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
from highway_sumo.env.scenarios import load_scenarios, sample
from highway_sumo.files import atomic_write_text
from highway_sumo.rollout.episode import drive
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
                        help="write the winner to configs/policies/tuned_reference.yaml")
    args = parser.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    candidates = dict(enumerate(draw_candidates(args.candidates, args.seed)))
    quick = run_stage(candidates, args.quick_episodes, args.quick_samples, args.workers, "stage 1")
    quick["feasible"] = feasible(quick)
    ranked = quick[quick["feasible"] & (quick["candidate"] != 0)].sort_values("progress_m", ascending=False)
    finalists = [0] + list(ranked["candidate"].head(args.finalists))
    full = run_stage({i: candidates[i] for i in finalists}, args.episodes, args.samples, args.workers, "stage 2")
    full["feasible"] = feasible(full)
    params = pd.DataFrame([{"candidate": i, **p} for i, p in candidates.items()])
    table = params.merge(quick.add_prefix("quick_").rename(columns={"quick_candidate": "candidate"}), on="candidate")
    table = table.merge(full.add_prefix("full_").rename(columns={"full_candidate": "candidate"}), on="candidate",
                        how="left")
    atomic_write_text(out / "search.csv", table.to_csv(index=False))
    winners = full[full["feasible"] & (full["candidate"] != 0)].sort_values("progress_m", ascending=False)
    winner = int(winners["candidate"].iloc[0]) if len(winners) else 0
    shown = full.copy()
    shown.insert(1, "winner", shown["candidate"] == winner)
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


if __name__ == "__main__":
    main()
