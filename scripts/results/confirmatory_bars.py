"""The pre-registered bars of a confirmatory run (docs/results/driver/preregistration.md), judged from
its looks' tables: each run's and each baseline's random-traffic episodes.csv, and the scenarios'
samples.csv. Prints the verdict table and, with ``--out``, copies the per-episode and per-sample CSVs
there with it, so that every interval recomputes.

    python scripts/results/confirmatory_bars.py --run 10=runs/confirm/looks/seed10/random ... \\
        --baseline reference=runs/confirm/looks/reference/random \\
        --baseline tuned_reference=runs/confirm/looks/tuned_reference/random \\
        --samples runs/confirm/looks/baselines_scenarios/samples.csv --samples runs/confirm/looks/scenarios_D/samples.csv \\
        [--seeds-expected 5] [--out docs/results/driver/confirmatory]

A bar that needs every pre-registered seed says "pending" while fewer are in.
"""

from __future__ import annotations

import argparse
import json
import shutil
from pathlib import Path

import numpy as np
import pandas as pd

from highway_sumo.analysis.tables import markdown
from highway_sumo.evaluation.statistics import t_interval, wilson_interval

MAX_COLLISIONS = 3  # in the 500 episodes of five runs
MAX_SEED_COLLISIONS = 1  # in one run's 100 episodes
MAX_LANE_CHANGE_RATIO = 1.5  # against tuned_reference's


def _pairs(items: list[str], what: str) -> dict[str, Path]:
    out = {}
    for item in items:
        name, _, folder = item.partition("=")
        if not folder:
            raise SystemExit(f"--{what} {item}: expected NAME=FOLDER")
        out[name] = Path(folder)
    return out


def judge(runs: dict[str, pd.DataFrame], baselines: dict[str, pd.DataFrame], samples: pd.DataFrame,
          run_policies: dict[str, str], expected: int) -> tuple[pd.DataFrame, pd.DataFrame]:
    """The bars (one row each: value, bar, verdict) and the per-seed table."""
    complete = len(runs) >= expected
    pending = "pending" if not complete else None
    rows, seeds = [], []
    # 1. collisions
    collisions = sum(int(t["collision"].sum()) for t in runs.values())
    episodes = sum(len(t) for t in runs.values())
    low, high = wilson_interval(collisions, episodes)
    rows.append({"bar": "1. collisions", "value": f"{collisions}/{episodes} [{low:.3f}, {high:.3f}]",
                 "bar value": f"at most {MAX_COLLISIONS} in {100 * expected}",
                 "verdict": "fails" if collisions > MAX_COLLISIONS else pending or "holds"})
    # 2. families: the runs pooled against each baseline on the same samples
    pooled = samples[samples["policy"].isin(run_policies.values())]
    missing = max(expected - len(runs), 0)
    family_fail, decided = [], False
    for family, group in pooled.groupby("scenario"):
        rate = group["passed"].mean()
        per_seed = len(group) // max(len(runs), 1)
        # the best the missing seeds could make of it: every one of their samples passed
        best = (group["passed"].sum() + missing * per_seed) / (len(group) + missing * per_seed)
        for base in ("reference", "tuned_reference"):
            theirs = samples[(samples["policy"] == base) & (samples["scenario"] == family)]["passed"].mean()
            if rate < theirs:
                family_fail.append(f"{family} {rate:.2f} < {base} {theirs:.2f}")
                decided |= best < theirs
    rows.append({"bar": "2. families", "value": "; ".join(family_fail) or "every family at least both baselines",
                 "bar value": "every family >= reference and tuned_reference",
                 "verdict": "fails" if decided or (family_fail and not missing) else
                 "pending" if family_fail or missing else "holds"})
    # 3. progress: a t-interval over the runs' means wholly above tuned_reference's over its episodes
    means = np.array([t["distance"].mean() for t in runs.values()])
    tuned = baselines["tuned_reference"]["distance"].to_numpy(dtype=float)
    t_low, t_high = t_interval(tuned)
    if len(means) >= 2:
        r_low, r_high = t_interval(means)
        value = f"{means.mean():.0f} [{r_low:.0f}, {r_high:.0f}] vs {tuned.mean():.0f} [{t_low:.0f}, {t_high:.0f}]"
        if not missing:
            verdict = "holds" if r_low > t_high else "fails"
        else:  # fails already if no progress of the missing seeds (all alike, the kindest case) lifts it
            best = max(t_interval(np.concatenate([means, np.full(missing, x)]))[0]
                       for x in np.linspace(means.mean(), means.mean() + 5000.0, 501))
            verdict = "fails" if best <= t_high else "pending"
    else:
        value, verdict = f"{means.mean():.0f} (one run) vs {tuned.mean():.0f} [{t_low:.0f}, {t_high:.0f}]", "pending"
    rows.append({"bar": "3. progress", "value": value, "bar value": "runs' t-interval above tuned_reference's",
                 "verdict": verdict})
    # 4. lane changes
    changes = float(np.mean([t["lane_changes"].mean() for t in runs.values()]))
    tuned_changes = float(baselines["tuned_reference"]["lane_changes"].mean())
    rows.append({"bar": "4. lane changes", "value": f"{changes:.2f} vs {tuned_changes:.2f} (x{changes / tuned_changes:.2f})",
                 "bar value": f"at most x{MAX_LANE_CHANGE_RATIO}",
                 "verdict": "fails" if changes > MAX_LANE_CHANGE_RATIO * tuned_changes else pending or "holds"})
    # 5. spread: every seed on its own
    reference = samples[samples["policy"] == "reference"].groupby("scenario")["passed"].mean()
    spread_fail = []
    for seed, table in runs.items():
        mine = samples[samples["policy"] == run_policies[seed]].groupby("scenario")["passed"].mean()
        below = [f for f in mine.index if mine[f] < reference.get(f, 0.0)]
        k = int(table["collision"].sum())
        seeds.append({"seed": seed, "episodes": len(table), "collisions": k,
                      "progress_m": table["distance"].mean(), "lane_changes": table["lane_changes"].mean(),
                      "samples_passed": int(samples[samples["policy"] == run_policies[seed]]["passed"].sum()),
                      **{f: mine.get(f, float("nan")) for f in reference.index},
                      "below the reference in": ", ".join(below) or "-"})
        if k > MAX_SEED_COLLISIONS or below:
            spread_fail.append(seed)
    rows.append({"bar": "5. spread", "value": f"seeds failing: {', '.join(spread_fail) or 'none'}",
                 "bar value": f"every seed: <= {MAX_SEED_COLLISIONS} collision in 100, every family >= reference",
                 "verdict": "fails" if spread_fail else pending or "holds"})
    return pd.DataFrame(rows), pd.DataFrame(seeds)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--run", action="append", required=True, metavar="SEED=EVAL_DIR")
    parser.add_argument("--baseline", action="append", required=True, metavar="NAME=EVAL_DIR")
    parser.add_argument("--samples", action="append", required=True, help="a scenarios samples.csv (repeatable)")
    parser.add_argument("--seeds-expected", type=int, default=5)
    parser.add_argument("--out", default=None)
    args = parser.parse_args()
    run_dirs, base_dirs = _pairs(args.run, "run"), _pairs(args.baseline, "baseline")
    runs = {seed: pd.read_csv(d / "episodes.csv") for seed, d in run_dirs.items()}
    baselines = {name: pd.read_csv(d / "episodes.csv") for name, d in base_dirs.items()}
    samples = pd.concat([pd.read_csv(p) for p in args.samples], ignore_index=True)
    # a run's policy in samples.csv is its run folder, the one its evaluation.json names
    run_policies = {}
    for seed, folder in run_dirs.items():
        network = json.loads((folder / "evaluation.json").read_text())["network"]  # RUN/model.pt, or a name
        run_policies[seed] = str(Path(network).parent) if network.endswith(".pt") else network
        if run_policies[seed] not in set(samples["policy"]):
            raise SystemExit(f"--run {seed}: no samples of {run_policies[seed]} (its evaluation.json's run) in "
                             f"--samples, which hold {sorted(set(samples['policy']))}")
    bars, per_seed = judge(runs, baselines, samples, run_policies, args.seeds_expected)
    text = (markdown(bars, ".2f") + "\n\nPer seed (family columns: pass rate on the 20 samples):\n\n"
            + markdown(per_seed, ".2f") + "\n")
    print(text)
    if args.out:
        out = Path(args.out)
        out.mkdir(parents=True, exist_ok=True)
        for name, folder in {**{f"seed{s}": d for s, d in run_dirs.items()}, **base_dirs}.items():
            (out / name).mkdir(exist_ok=True)
            shutil.copy(folder / "episodes.csv", out / name / "episodes.csv")
        samples.to_csv(out / "samples.csv", index=False)
        (out / "bars.md").write_text(text)


if __name__ == "__main__":
    main()
