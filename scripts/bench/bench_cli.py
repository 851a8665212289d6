"""Wall time of short highway-sumo commands, what a user waits for before the first line of output.

Each command runs in a fresh interpreter, so its imports count. With ``--against SRC`` (the ``src``
folder of another checkout, e.g. a ``git worktree`` of an older commit) the two take turns command
by command, and the ratio is printed: a busy machine slows both alike.

    python scripts/bench/bench_cli.py [--rounds 2] [--against /tmp/old/src]
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pandas as pd

# label: (arguments, the exit status expected: 2 is a one-line error)
COMMANDS = {
    "evaluate, a bad --set": (["evaluate", "--policy", "reference", "--set", "traffic.density"], 2),
    "evaluate reference, 1 episode": (["evaluate", "--policy", "reference", "--episodes", "1", "--set",
                                       "simulation.episode_s=3", "--no-progress"], 0),
    "scenarios reference, 1 sample": (["scenarios", "--policy", "reference", "--family", "cut_in", "--samples", "1",
                                       "--no-progress"], 0),
    "train, a missing config": (["train", "--config", "missing.yaml"], 2),
}


def timed(src: str | None, args: list[str], expected: int, out: Path) -> float:
    env = dict(os.environ, **({"PYTHONPATH": src} if src else {}))
    start = time.perf_counter()
    proc = subprocess.run([sys.executable, "-m", "highway_sumo.cli", *args, "--out", str(out)], cwd=out.parent,
                          env=env, capture_output=True, text=True, timeout=600)
    elapsed = time.perf_counter() - start
    if proc.returncode != expected:
        sys.exit(f"{' '.join(args)} ({src or 'this checkout'}) exited {proc.returncode}, not {expected}: "
                 f"{proc.stderr.strip()[-500:]}")
    return elapsed


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=2)
    parser.add_argument("--against", default=None, help="another checkout's src folder, timed in turn")
    args = parser.parse_args()
    trees = {"this": None, **({"against": args.against} if args.against else {})}
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for label, (command, expected) in COMMANDS.items():
            times = {name: [] for name in trees}
            for r in range(args.rounds):
                for name, src in trees.items():
                    times[name].append(timed(src, command, expected, Path(tmp) / f"{name}_{r}_{len(rows)}"))
            row = {"command": label, **{f"{name} s": min(t) for name, t in times.items()}}
            if args.against:
                row["against / this"] = row["against s"] / row["this s"]
            rows.append(row)
    print(pd.DataFrame(rows).to_string(index=False, float_format=lambda x: f"{x:.2f}"))
    print("(the fastest of", args.rounds, "rounds each)")


if __name__ == "__main__":
    main()
