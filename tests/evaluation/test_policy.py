"""The policy spec: bare names are the fixed policies, anything else a run folder; each evaluates."""

from pathlib import Path

import pandas as pd
import pytest

from highway_sumo.evaluation.evaluate import evaluate
from highway_sumo.evaluation.policy import PolicySpec, load_policy
from highway_sumo.training.run_files import RunFolderError


@pytest.mark.parametrize("text, fixed, run", [
    ("reference", "reference", None), ("idle", "idle", None), ("random", "random", None),
    ("./reference", None, Path("reference")), ("runs/ddqn_seed0", None, Path("runs/ddqn_seed0")),
])
def test_parse_tells_fixed_policies_from_run_folders(text, fixed, run):
    spec = PolicySpec.parse(text)
    assert (spec.fixed, spec.run) == (fixed, run)
    assert PolicySpec.parse(spec) is spec


def test_a_spec_is_one_thing_or_the_other():
    with pytest.raises(ValueError, match="one of a fixed policy, a run folder and an SB3 model"):
        PolicySpec(fixed="idle", run=Path("x"))
    with pytest.raises(ValueError, match="one of a fixed policy, a run folder and an SB3 model"):
        PolicySpec(run=Path("x"), sb3=Path("m.zip"))
    assert PolicySpec.parse("models/m.zip").sb3 == Path("models/m.zip")
    with pytest.raises(ValueError, match="unknown fixed policy 'greedy'"):
        PolicySpec(fixed="greedy")


def test_a_run_folder_that_is_not_one_is_named(tmp_path):
    with pytest.raises(RunFolderError, match="is not a run folder: config.yaml is missing"):
        load_policy(PolicySpec(run=tmp_path))


def test_every_fixed_policy_evaluates(tmp_path):
    rows = {}
    for name in ("reference", "idle", "random"):
        _, out = evaluate(name, episodes=1, out_dir=tmp_path / name, env_overrides={"simulation.episode_s": 5.0})
        rows[name] = pd.read_csv(out / "episodes.csv").iloc[0]
    assert {r["policy"] for r in rows.values()} == {"reference", "idle", "random"}
    assert all(r["seed"] == 1_000_000_000 for r in rows.values())  # the same held-out traffic
    assert rows["idle"]["lane_changes"] == 0
