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



def test_a_look_that_cannot_be_recorded_leaves_no_result(tmp_path, capsys, monkeypatch):
    """The ledger is checked before anything is run, and the tables are written only after it holds the row."""
    common = ["--policy", "reference", "--confirmatory", "--no-progress"]
    (tmp_path / "a_file").write_text("x")
    bad = {str(tmp_path / "a_file" / "l.csv"): "is a file, not a folder",
           str(tmp_path): "is a folder",
           str(tmp_path / "l.txt"): "the ledger is a .csv file",
           str(tmp_path / "new" / "deeper" / "l.csv"): "does not exist",
           }
    other = tmp_path / "other.csv"
    other.write_text("a,b\n1,2\n")
    bad[str(other)] = "has the columns"
    for ledger, message in bad.items():
        for command in (["evaluate", "--episodes", "2"], ["scenarios", "--family", "cut_in", "--samples", "1"]):
            out = tmp_path / "out"
            assert main([*command, *common, "--ledger", ledger, "--out", str(out)]) == 2
            err = capsys.readouterr().err
            assert message in err and "Traceback" not in err
            assert not any(out.glob("*.csv")), (command, ledger)
    assert not (tmp_path / "new").exists()
    # the default ledger is relative to the working directory: elsewhere it is refused, not created
    monkeypatch.chdir(tmp_path)
    assert main(["evaluate", "--episodes", "2", *common, "--out", str(tmp_path / "out2")]) == 2
    assert "has no docs/results" in capsys.readouterr().err and not (tmp_path / "docs").exists()


def test_a_policy_or_family_named_twice_is_one_run(tmp_path, capsys):
    ledger = tmp_path / "ledger.csv"
    assert main(["scenarios", "--policy", "reference", "--policy", "reference", "--family", "cut_in", "--family",
                 "cut_in", "--samples", "1", "--confirmatory", "--ledger", str(ledger), "--out", str(tmp_path / "o"),
                 "--no-progress"]) == 0
    assert len(pd.read_csv(ledger)) == 1
    assert len(pd.read_csv(tmp_path / "o" / "samples.csv")) == 1
