"""Critical-scenario samples played in worker processes are judged as one process judges them (rollout/runner.py)."""

from pathlib import Path

import pandas as pd

from highway_sumo.evaluation.scenarios import run_scenarios

BEST = str(Path(__file__).resolve().parents[2] / "models" / "best")


def test_two_workers_write_the_scenario_tables_of_one(tmp_path):
    # a baseline, a degenerate control that fails samples (their FCD is kept) and a trained run folder, whose
    # network each worker loads itself
    policies, families = ["reference", "brake", BEST], ["cut_in", "stopped_vehicle"]
    one_families, one = run_scenarios(policies, families, samples=3, out_dir=tmp_path / "one")
    two_families, two = run_scenarios(policies, families, samples=3, out_dir=tmp_path / "two", workers=2)
    pd.testing.assert_frame_equal(one_families, two_families)
    fcd = ["fcd"]
    pd.testing.assert_frame_equal(one.drop(columns=fcd), two.drop(columns=fcd))
    relative = [list(table["fcd"].str.replace(str(tmp_path / name), "")) for table, name in ((one, "one"), (two, "two"))]
    assert relative[0] == relative[1]
    assert not one.loc[one["policy"] == "brake", "passed"].all()  # the control fails: its FCD path is tried
    kept = sorted(p.relative_to(tmp_path / "two") for p in (tmp_path / "two").glob("fcd/*/*.xml"))
    assert kept == sorted(Path(f).relative_to(tmp_path / "two") for f in two.loc[~two["passed"], "fcd"])
    on_disk = pd.read_csv(tmp_path / "two" / "samples.csv")
    assert len(on_disk) == len(policies) * len(families) * 3
