"""Every confirmatory evaluation lands in the ledger, with what was run and a hash of the policy."""

from pathlib import Path

import pandas as pd

from highway_sumo.cli import main
from highway_sumo.evaluation.ledger import config_hash
from highway_sumo.evaluation.policy import PolicySpec
from highway_sumo.seeds import CONFIRMATORY_SAMPLE_BASE, CONFIRMATORY_SEED_BASE

BEST = Path(__file__).resolve().parents[2] / "models" / "best"


def test_confirmatory_runs_are_recorded(tmp_path, capsys):
    ledger = tmp_path / "ledger.csv"
    assert main(["evaluate", "--policy", "reference", "--episodes", "2", "--confirmatory", "--ledger", str(ledger),
                 "--out", str(tmp_path / "ev"), "--no-progress"]) == 0
    assert main(["scenarios", "--policy", "reference", "--family", "cut_in", "--samples", "2", "--confirmatory",
                 "--ledger", str(ledger), "--out", str(tmp_path / "sc"), "--no-progress"]) == 0
    rows = pd.read_csv(ledger)
    assert list(rows["command"]) == ["evaluate", "scenarios (1 scenarios)"]
    assert rows["range"].iloc[0] == f"{CONFIRMATORY_SEED_BASE}..{CONFIRMATORY_SEED_BASE + 1}"
    assert rows["range"].iloc[1] == f"{CONFIRMATORY_SAMPLE_BASE}..{CONFIRMATORY_SAMPLE_BASE + 1}"
    assert rows["result"].iloc[0].startswith("collisions 0/2") and rows["result"].iloc[1] == "cut_in 2/2"
    assert set(pd.read_csv(tmp_path / "ev" / "episodes.csv")["seed"]) == {CONFIRMATORY_SEED_BASE,
                                                                            CONFIRMATORY_SEED_BASE + 1}


def test_development_runs_cannot_reach_the_confirmatory_range(tmp_path, capsys):
    assert main(["scenarios", "--first-sample", str(CONFIRMATORY_SAMPLE_BASE), "--out", str(tmp_path / "o"),
                 "--no-progress"]) == 2
    assert "confirmatory samples" in capsys.readouterr().err


def test_a_run_is_hashed_by_its_config_and_network():
    spec = PolicySpec.parse(str(BEST))
    assert len(config_hash(spec)) == 16 and config_hash(spec) == config_hash(spec)
    assert config_hash(PolicySpec.parse("reference")) == "reference"
