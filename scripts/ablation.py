"""An ablation table: trained runs (one row per configuration, one or more training seeds each) and
the reference model, on the same held-out test seeds of the paper scenario.

Each run is evaluated greedily into RUN/eval_paper (reused when there), then every row gets the
intervals of highway_sumo.evaluation.statistics (Wilson for collisions, hierarchical bootstrap
over seeds and episodes otherwise) and the training wall time per seed.

    python scripts/ablation.py --row "paper ddqn=runs/ddqn_seed0" \\
        --row "ddqn_best=runs/ddqn_best_seed0,runs/ddqn_best_seed1" --out docs/results/ablation

``--append`` keeps the rows already in OUT (whose run folders may be gone) and adds the new ones.
A row's runs may name a network file other than model.pt: ``RUN:model_last.pt`` (evaluated into
RUN/eval_paper_model_last).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import pandas as pd

from highway_sumo.evaluation.evaluate import REFERENCE, SUMMARY_METRICS, evaluate
from highway_sumo.training.run_files import RunFolder, atomic_write_text
from highway_sumo.evaluation.statistics import SAFE_SPEED, short_number, summarise

COLUMNS = {"distance": "progress (m)", "collision": "collision rate", "normalised_return": "normalised return",
           SAFE_SPEED: "speed, collision-free (m/s)"}


def episodes_of(run: str, test_episodes: int, reference_dir: Path) -> pd.DataFrame:
    folder, _, model = run.partition(":")
    out = reference_dir if run == REFERENCE else Path(folder) / ("eval_paper" + (f"_{Path(model).stem}" if model else ""))
    if not (out / "evaluation.json").exists():
        evaluate(folder, episodes=test_episodes, out_dir=out, model=model or None)
    return pd.read_csv(out / "episodes.csv")


def training_wall_time(run: str) -> float:
    """From train_summary.json; a run stopped early has only its checkpoint (which model.pt matches)."""
    folder = RunFolder(run.partition(":")[0])
    if folder.summary.exists():
        return json.loads(folder.summary.read_text())["training_wall_time_s"]
    return float(folder.load(folder.checkpoint)["wall_time_s"])


def cell(row: dict, metric: str) -> str:
    text = f"{short_number(row['mean'])} [{short_number(row['ci95_low'])}, {short_number(row['ci95_high'])}]"
    return f"{text} ({round(row['mean'] * row['n'])}/{row['n']})" if metric == "collision" else text


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--row", action="append", required=True, metavar="LABEL=RUN[,RUN...]")
    parser.add_argument("--test-episodes", type=int, default=50)
    parser.add_argument("--out", default="docs/results/ablation")
    parser.add_argument("--append", action="store_true", help="keep the rows already in OUT, add these")
    args = parser.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)

    rows, records = ([] if args.append else [("reference", [REFERENCE])]), []
    for spec in args.row:
        label, _, runs = spec.partition("=")
        rows.append((label, runs.split(",")))
    lines = ["| configuration | seeds | " + " | ".join(COLUMNS.values()) + " | progress per seed (m) | "
             "training wall time per seed (s) |", "| --- " * (len(COLUMNS) + 4) + "|"]
    if args.append:
        lines = (out / "ablation_table.md").read_text().splitlines()
        records = pd.read_csv(out / "ablation.csv").to_dict("records")
    for label, runs in rows:
        per_seed = [episodes_of(r, args.test_episodes, out / "reference_eval") for r in runs]
        table = summarise(per_seed, SUMMARY_METRICS).set_index("metric")
        walls = [] if runs == [REFERENCE] else [training_wall_time(r) for r in runs]
        seeds = "-" if runs == [REFERENCE] else ", ".join(
            str(RunFolder(r.partition(":")[0]).read_config()[0].training.seed) for r in runs)
        cells = [cell(table.loc[m].to_dict(), m) for m in COLUMNS]
        per_seed_progress = "-" if runs == [REFERENCE] else ", ".join(
            f"{float(x):.0f}" for x in str(table.loc["distance", "per_seed"]).split(";"))
        lines.append(f"| {label} | {seeds} | " + " | ".join(cells) + f" | {per_seed_progress} | "
                     + (", ".join(f"{w:.0f}" for w in walls) or "-") + " |")
        for metric, r in table.iterrows():
            records.append({"configuration": label, "runs": ";".join(runs), "metric": metric, **r.to_dict()})
    atomic_write_text(out / "ablation.csv", pd.DataFrame(records).to_csv(index=False))
    atomic_write_text(out / "ablation_table.md", "\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
