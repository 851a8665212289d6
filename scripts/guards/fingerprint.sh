#!/bin/bash
# Fingerprints of a short training run, its evaluation, the reference, an FCD and a log replay of it:
# run before and after a restructuring and diff the output (identical = behaviour unchanged).
#   PYTHON=.venv/bin/python scripts/guards/fingerprint.sh /tmp/fp_before > before.txt   # then change the code, and
#   PYTHON=.venv/bin/python scripts/guards/fingerprint.sh /tmp/fp_after > after.txt; diff before.txt after.txt
# metrics.csv is compared without its wall-time column, FCD without its header (date, paths: the run's and the net's).
set -e
out=$1; rm -rf $out; mkdir -p $out
cat > $out/agent.yaml <<'Y'
name: det
env: {config: null, overrides: {simulation: {episode_s: 30.0}, traffic: {vehicles: 20}}}
network: {kind: dueling, trunk: [32], stream_units: 16, aggregation: max}
dqn: {batch_size: 16, buffer_size: 2000, warmup_frames: 32, epsilon_anneal_frames: 300, hard_update_period: 20}
training: {episodes: 25, seed: 3, workers: 1, frames_per_batch: 10, checkpoint_every_episodes: 10}
evaluation: {episodes: 3}
Y
PY=${PYTHON:-python}
nice $PY -m highway_sumo.cli train --config $out/agent.yaml --out $out/run --no-progress > /dev/null 2>&1
nice $PY -m highway_sumo.cli evaluate --policy reference --episodes 4 --out $out/ref --fcd $out/fcd --no-progress > /dev/null 2>&1
nice $PY -m highway_sumo.cli evaluate --policy $out/run --episodes 3 --out $out/eval --no-progress > /dev/null 2>&1
f=$(ls $out/fcd/*.xml | head -1)
nice $PY -m highway_sumo.cli evaluate --policy idle --episodes 2 --out $out/replayed --set traffic.source=fcd --set traffic.replay_fcd=$f --no-progress > /dev/null 2>&1 || echo "replayed failed"
cut -d, -f1-20 $out/run/metrics.csv | md5sum | cut -c1-32
md5sum $out/run/model.pt | cut -c1-32
for d in ref eval replayed; do md5sum $out/$d/episodes.csv $out/$d/actions.csv | cut -c1-32; done
for f in $out/fcd/*.xml; do grep -v "generated on\|fcd-output value\|net-file value" $f | md5sum | cut -c1-32; done
