"""An ablation table: trained runs (one row per configuration, one or more training seeds each) and
the reference model, on the same held-out test seeds of the paper scenario.

Each run is evaluated greedily into RUN/eval_paper (reused when there), then every row gets the
intervals of highway_sumo.evaluation.statistics (Wilson for collisions, hierarchical bootstrap
over seeds and episodes otherwise) and the training wall time per seed.

    python scripts/results/ablation.py --row "paper ddqn=runs/ddqn_seed0" \\
        --row "ddqn_best=runs/ddqn_best_seed0,runs/ddqn_best_seed1" --out docs/results/ablation

A round can instead be one manifest beside its table, so that every row can be rerun from nothing:

    python scripts/results/ablation.py --manifest docs/results/ablation/round_unsafe_lane_change_cost.yaml

    runs: runs/ablation            # where the run folders go (RUNS/NAME_seedS)
    test_episodes: 50
    rows:
      - label: ddqn_best + unsafe-lane-change cost 0.1, 1000 ep
        config: configs/ddqn_best_unsafe_lane_change_cost_0.1.yaml   # relative to the manifest, or a shipped name
        seeds: [0]

Each row's runs are trained first where they are not finished (a checkpointed one is resumed).

``--append`` keeps the rows already in OUT (whose run folders may be gone) and adds the new ones.
A row's runs may name a network file other than model.pt: ``RUN:model_last.pt`` (evaluated into
RUN/eval_paper_model_last).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import pandas as pd

from highway_sumo.config import config_path, load_agent_config, load_yaml
from highway_sumo.errors import ConfigError, HighwaySumoError
from highway_sumo.evaluation.evaluate import REFERENCE, SUMMARY_METRICS, evaluated_episodes
from highway_sumo.files import atomic_write_text
from highway_sumo.training.run_files import RunFolder
from highway_sumo.evaluation.statistics import SAFE_SPEED, short_number, summarise
from highway_sumo.training.train import train

COLUMNS = {"distance": "progress (m)", "collision": "collision rate", "normalised_return": "normalised return",
           SAFE_SPEED: "speed, collision-free (m/s)"}


def episodes_of(run: str, test_episodes: int, reference_dir: Path) -> pd.DataFrame:
    folder, _, model = run.partition(":")
    out = reference_dir if run == REFERENCE else Path(folder) / ("eval_paper" + (f"_{Path(model).stem}" if model else ""))
    return evaluated_episodes(folder, out, episodes=test_episodes, model=model or None)


def manifest_rows(path: Path) -> tuple[list[tuple[str, list[str]]], int]:
    """The rows of a round's manifest, every run trained where it is not finished; and its test episodes."""
    data = load_yaml(path)
    unknown = set(data) - {"runs", "test_episodes", "rows"}
    if unknown or not isinstance(data.get("rows"), list) or not data["rows"]:
        raise ConfigError(f"{path}: a manifest has runs, test_episodes and a non-empty list of rows"
                          + (f" (unknown: {sorted(unknown)})" if unknown else ""))
    runs_dir = Path(data.get("runs", "runs/ablation"))
    rows = []
    for k, row in enumerate(data["rows"]):
        if not isinstance(row, dict) or set(row) != {"label", "config", "seeds"} or not row["seeds"]:
            raise ConfigError(f"{path}: rows[{k}] needs exactly label, config and seeds (a non-empty list)")
        config = path.parent / str(row["config"])
        config = config if config.exists() else config_path(str(row["config"]), "agent")
        folders = []
        for seed in row["seeds"]:
            agent, env = load_agent_config(config, **{"training.seed": seed})
            folder = RunFolder(runs_dir / f"{agent.name}_seed{seed}")
            if folder.state != "finished":
                print(f"training {agent.name} seed {seed} into {folder.root}", flush=True)
                train(agent, env, folder.root, resume=folder.state == "checkpointed")
            folders.append(str(folder.root))
        rows.append((str(row["label"]), folders))
    return rows, int(data.get("test_episodes", 50))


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
    parser.add_argument("--row", action="append", default=[], metavar="LABEL=RUN[,RUN...]")
    parser.add_argument("--manifest", default=None, help="a round's manifest (rows of label, config, seeds): "
                        "trains what is missing, then the table")
    parser.add_argument("--test-episodes", type=int, default=None, help="default: the manifest's, else 50")
    parser.add_argument("--out", default=None, help="default: the manifest's folder, else docs/results/ablation")
    parser.add_argument("--append", action="store_true", help="keep the rows already in OUT, add these")
    args = parser.parse_args()
    if not args.row and not args.manifest:
        parser.error("give --row LABEL=RUN[,RUN...] or --manifest FILE")
    try:
        planned, manifest_episodes = manifest_rows(Path(args.manifest)) if args.manifest else ([], 50)
    except HighwaySumoError as err:
        parser.exit(2, f"ablation.py: error: {err}\n")
    test_episodes = args.test_episodes or manifest_episodes
    out = Path(args.out or (Path(args.manifest).parent if args.manifest else "docs/results/ablation"))
    out.mkdir(parents=True, exist_ok=True)

    rows, records = ([] if args.append else [("reference", [REFERENCE])]), []
    rows += planned
    for spec in args.row:
        label, _, runs = spec.partition("=")
        rows.append((label, runs.split(",")))
    lines = ["| configuration | seeds | " + " | ".join(COLUMNS.values()) + " | progress per seed (m) | "
             "training wall time per seed (s) |", "| --- " * (len(COLUMNS) + 4) + "|"]
    if args.append:
        lines = (out / "ablation_table.md").read_text().splitlines()
        records = pd.read_csv(out / "ablation.csv").to_dict("records")
    for label, runs in rows:
        per_seed = [episodes_of(r, test_episodes, out / "reference_eval") for r in runs]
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
