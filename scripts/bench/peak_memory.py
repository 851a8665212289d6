"""Peak memory of a command and every process it starts (training workers, experiment jobs).

    python scripts/bench/peak_memory.py -- highway-sumo experiment best --jobs 3

Samples /proc every ``--every`` seconds while the command runs and prints the peak of the whole
process tree's resident memory, both as the sum of each process's RSS (shared pages, such as
torch's libraries, counted once per process: an overstatement) and as the sum of PSS (each shared
page split among the processes that map it: what the tree costs the machine), and the largest
single process (the kernel's ru_maxrss of the waited-for children). Linux only.
"""

from __future__ import annotations

import argparse
import os
import resource
import subprocess
import sys
import time


def children() -> dict[int, list[int]]:
    """Every process's children, from /proc/PID/stat."""
    found: dict[int, list[int]] = {}
    for name in os.listdir("/proc"):
        if name.isdigit():
            try:
                parent = int(open(f"/proc/{name}/stat").read().rsplit(")", 1)[1].split()[1])
            except (OSError, IndexError, ValueError):
                continue  # gone meanwhile
            found.setdefault(parent, []).append(int(name))
    return found


def kib(pid: int, path: str, field: str) -> int:
    try:
        with open(f"/proc/{pid}/{path}") as f:
            return next((int(line.split()[1]) for line in f if line.startswith(field)), 0)
    except OSError:
        return 0


def tree_memory(root: int) -> tuple[int, int]:
    """(sum of RSS, sum of PSS) in KiB over ``root`` and its descendants."""
    tree, rss, pss, stack = children(), 0, 0, [root]
    while stack:
        pid = stack.pop()
        rss += kib(pid, "status", "VmRSS:")
        pss += kib(pid, "smaps_rollup", "Pss:")
        stack += tree.get(pid, [])
    return rss, pss


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--every", type=float, default=0.5, help="seconds between samples")
    parser.add_argument("command", nargs=argparse.REMAINDER, help="the command, after --")
    args = parser.parse_args()
    command = args.command[1:] if args.command[:1] == ["--"] else args.command
    if not command:
        parser.error("give the command to measure after --")
    proc = subprocess.Popen(command)
    peak_rss = peak_pss = 0
    while proc.poll() is None:
        rss, pss = tree_memory(proc.pid)
        peak_rss, peak_pss = max(peak_rss, rss), max(peak_pss, pss)
        time.sleep(args.every)
    largest = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    print(f"peak memory of the process tree: PSS {peak_pss / 1024:.0f} MiB (RSS summed over its processes "
          f"{peak_rss / 1024:.0f} MiB); largest process {largest / 1024:.0f} MiB; exit status {proc.returncode}")
    sys.exit(proc.returncode)


if __name__ == "__main__":
    main()
