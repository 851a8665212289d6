"""Time to a trusted driver: one recipe run from nothing to a selected and checked model.pt.

Trains ``--config`` (default ddqn_best) on one seed in a subprocess, exactly as
``highway-sumo train`` does, then prints the wall time of each stage from the run's
train_summary.json (training; model selection: scoring the candidates and the check on further
validation seeds) and the peak resident memory of the run (the training process and its worker
processes, as the kernel reports the largest of them). Run it alone on the machine.

    python scripts/bench/bench_recipe.py [--config ddqn_best] [--seed 5] [--episodes N] [--out runs/bench_recipe]
"""

from __future__ import annotations

import argparse
import json
import resource
import subprocess
import sys
import time
from pathlib import Path


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--config", default="ddqn_best")
    parser.add_argument("--seed", type=int, default=5)
    parser.add_argument("--episodes", type=int, default=None, help="override training.episodes (a shorter check)")
    parser.add_argument("--out", default="runs/bench_recipe")
    args = parser.parse_args()
    command = [sys.executable, "-m", "highway_sumo.cli", "train", "--config", args.config, "--seed", str(args.seed),
               "--out", args.out, "--overwrite", "--no-progress"]
    if args.episodes is not None:
        command += ["--episodes", str(args.episodes)]
    start = time.perf_counter()
    done = subprocess.run(command)
    wall = time.perf_counter() - start
    if done.returncode != 0:
        sys.exit(f"training failed (exit {done.returncode}): {' '.join(command)}")
    summary = json.loads((Path(args.out) / "train_summary.json").read_text())
    check = summary.get("model_validation") or {}
    peak_mib = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024  # KiB on Linux
    training, selection = summary["training_wall_time_s"], summary.get("validation_time_s", 0.0)
    print(f"recipe {args.config}, seed {args.seed}: {wall / 60:.1f} min from nothing to model.pt")
    print(f"  training          {training / 60:6.1f} min")
    print(f"  model selection   {selection / 60:6.1f} min (scoring the candidates, then the check)")
    print(f"  the rest          {(wall - training - selection) / 60:6.1f} min (start, net, writing)")
    if check:
        print(f"  the check: {check['collisions']} collisions in {check['validation_episodes']} further validation "
              f"episodes, progress {check['distance']:.0f} m, normalised return {check['normalised_return']:.1f}")
    print(f"  peak RSS of one process of the run: {peak_mib:.0f} MiB")


if __name__ == "__main__":
    main()
