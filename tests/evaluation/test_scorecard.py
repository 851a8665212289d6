"""The scorecard of any driver against the baselines, end to end on real SUMO (2 episodes, 1 sample)."""

from pathlib import Path

import pandas as pd
import pytest

from highway_sumo.agents.reference import BASELINES
from highway_sumo.cli import main
from highway_sumo.evaluation.scorecard import COMPARED, random_traffic_row


def test_a_scorecard_holds_the_driver_against_every_baseline(tmp_path, capsys):
    out, cache = tmp_path / "card", tmp_path / "baselines"
    args = ["scorecard", "--policy", "crawl", "--episodes", "2", "--samples", "1", "--family", "cut_in",
            "--out", str(out), "--baselines", str(cache), "--no-progress"]
    assert main(args) == 0
    page = (out / "scorecard.md").read_text()
    for heading in ("## Random traffic", "## Critical scenarios", "## Against the baselines"):
        assert heading in page
    assert (out / "scorecard.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    random = pd.read_csv(out / "random_traffic.csv")
    assert list(random["driver"]) == ["crawl", *COMPARED] and set(BASELINES) < set(COMPARED)
    assert "| timer_layer (the layer alone) |" in page
    assert (random["episodes"] == 2).all()
    # crawling at 10 m/s: the slowest in random traffic, and the judge fails it on progress
    assert random.set_index("driver")["progress_m"].idxmin() == "crawl"
    families = pd.read_csv(out / "families.csv")
    mine = families[(families["driver"] == "crawl") & (families["scenario"] == "all")].iloc[0]
    assert mine["passed"] == 0 and mine["failed_progress"] == 1
    assert "**reference**" in page and "passes fewer samples in cut_in" in page
    failed = pd.read_csv(out / "samples.csv").query("policy == 'crawl' and not passed")["fcd"]
    assert len(failed) and all(Path(f).is_file() for f in failed)  # named where they lie, not in the staging folder
    # the baselines are kept and reused by the next scorecard of the same size
    kept = (cache / "samples.csv").stat().st_mtime_ns
    assert main(args[:2] + ["idle"] + args[3:]) == 0
    assert (cache / "samples.csv").stat().st_mtime_ns == kept
    assert "# Scorecard: idle" in (out / "scorecard.md").read_text()
    capsys.readouterr()


def test_a_bad_scorecard_request_is_one_line(tmp_path, capsys):
    assert main(["scorecard", "--policy", str(tmp_path / "no_run"), "--episodes", "2", "--out", str(tmp_path / "o"),
                 "--baselines", str(tmp_path / "b")]) == 2
    assert main(["scorecard", "--policy", "idle", "--episodes", "1", "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert "no_run" in err and "--episodes 1" in err and "Traceback" not in err


def test_the_random_traffic_row():
    episodes = pd.DataFrame({"distance": [2000.0, 2100.0, 2200.0], "collision": [False, True, False],
                             "lane_changes": [0, 0, 1]})
    steps = pd.DataFrame({"time_headway_s": [0.5, 2.0, float("inf"), 3.0]})
    row = random_traffic_row("x", episodes, steps)
    assert row["progress_m"] == pytest.approx(2100.0) and row["collisions"] == 1
    assert row["lane_changes_low"] >= 0.0  # a count's interval is cut at zero
    assert row["median_time_headway_s"] == pytest.approx(2.0) and row["short_headway_share"] == pytest.approx(0.25)
