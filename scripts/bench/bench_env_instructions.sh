#!/bin/bash
# Instructions (not seconds: a busy shared machine does not change them) that HighwaySumo-v0 spends on
# 10 paper episodes of a random policy, and the share of them that is SUMO's own step: valgrind's
# callgrind counts 12 and 2 episodes, and the difference leaves out Python's and torch's start-up.
# Takes ~3 minutes (both counts run at once).  Needs valgrind (Debian: apt install valgrind).
#   PYTHON=.venv/bin/python scripts/bench/bench_env_instructions.sh
set -e
PY=${PYTHON:-python}
command -v valgrind > /dev/null || { echo "valgrind is not installed (apt install valgrind)"; exit 1; }
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
cat > "$out/episodes.py" <<'PYEOF'
import sys
import numpy as np
from highway_sumo.env.highway_env import HighwaySumoEnv
env, rng = HighwaySumoEnv(), np.random.default_rng(0)
for seed in range(int(sys.argv[1])):
    env.reset(seed=seed)
    done = False
    while not done:
        _, _, terminated, truncated, _ = env.step(int(rng.integers(5)))
        done = terminated or truncated
env.close()
PYEOF
for n in 2 12; do
  valgrind --tool=callgrind --callgrind-out-file="$out/cg.$n" "$PY" "$out/episodes.py" $n > "$out/log.$n" 2>&1 &
done
wait
total() { callgrind_annotate "$out/cg.$1" | awk '/PROGRAM TOTALS/ {gsub(",", "", $1); print $1}'; }
sumo() { callgrind_annotate --inclusive=yes "$out/cg.$1" | awk '/libsumo::Simulation::step/ {gsub(",", "", $1); print $1; exit}'; }
all=$(( $(total 12) - $(total 2) )); step=$(( $(sumo 12) - $(sumo 2) ))
echo "10 episodes: $(( all / 1000000 )) M instructions, SUMO's step $(( step / 1000000 )) M"
awk -v a=$all -v s=$step 'BEGIN {printf "SUMO step / all = %.3f  (ours/floor in instructions, leaving the loads out of the floor)\n", s / a}'
