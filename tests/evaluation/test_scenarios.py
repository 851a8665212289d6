"""Critical scenarios end to end: every family with the reference and the shipped trained policy."""

from pathlib import Path

import pandas as pd
import pytest

from highway_sumo.env.scenarios import Criteria, load_scenarios
from highway_sumo.env.scenario_run import judge
from highway_sumo.evaluation.scenarios import check_policy, run_scenarios
from highway_sumo.sim.fcd import read_fcd

BEST = Path(__file__).resolve().parents[2] / "models" / "best"


def test_every_family_with_the_reference_and_a_trained_policy(tmp_path):
    families, samples = run_scenarios(["reference", BEST], samples=1, out_dir=tmp_path)
    names = {s.name for s in load_scenarios()}
    assert set(families["scenario"]) == names and len(families) == 2 * len(names)
    on_disk = pd.read_csv(tmp_path / "families.csv")
    assert list(on_disk["scenario"]) == list(families["scenario"])
    assert len(pd.read_csv(tmp_path / "samples.csv")) == 2 * len(names)
    for row in families.itertuples():
        assert 0 <= row.pass_ci95_low <= row.pass_rate <= row.pass_ci95_high <= 1
    # the reference model drives every family's first sample without a collision
    reference = samples[samples["policy"] == "reference"]
    assert not reference["collision"].any()
    # every failed sample left its FCD, readable for replay; a passed one left none
    for row in samples.itertuples():
        if row.passed:
            assert row.fcd == ""
        else:
            assert "ego" in set(read_fcd(row.fcd)["id"])
    kept = {p.name for p in tmp_path.glob("fcd/*/*.xml")}
    assert kept == {Path(f).name for f in samples.loc[~samples["passed"], "fcd"]}


def test_a_collision_no_competent_driver_avoids_is_reported_as_such(tmp_path):
    """A stopped car 60 m ahead of an ego at 30 m/s: braking at 5 m/s2 after 1.15 s cannot stop in
    time (34.5 + 90 m), so the competent driver collides and the sample is marked unavoidable."""
    scenario = tmp_path / "close_stop.yaml"
    scenario.write_text("family: stopped_vehicle\nduration_s: 10.0\nparameters:\n  ego_speed_mps: [30.0, 30.0]\n"
                        "  distance_m: [60.0, 60.0]\n  neighbours: {choices: [0]}\n")
    families, samples = run_scenarios(["idle"], [str(scenario)], samples=1, out_dir=None)
    assert samples["collision"].all() and not samples["avoidable"].any()
    assert families["unavoidable_collisions"].iloc[0] == 1 and families["ego_fault_collisions"].iloc[0] == 1


def test_check_policy_holds_a_policy_to_a_bar():
    check_policy("reference", ["stopped_vehicle"], samples=2, min_pass_rate=1.0)
    with pytest.raises(AssertionError, match="stopped_vehicle: passed 0/2.*sample 0: collision"):
        check_policy("idle", ["stopped_vehicle"], samples=2, not_worse_than="reference")


def test_the_criteria():
    row = {"collision": False, "collision_type": "", "collision_partner": "", "fault": "", "min_ttc_s": 0.8,
           "min_gap_m": 5.0, "forced_braking_mps2": 4.0, "ego_max_braking_mps2": 5.0, "distance": 300.0}
    assert judge(Criteria(), row) == ["time to collision 0.80 s below 1 s", "forced braking 4.00 m/s2 above 3"]
    assert judge(Criteria(min_ttc_s=None, max_forced_braking_mps2=None), row) == []
    crash = dict(row, collision=True, collision_type="collision", collision_partner="lead", fault="ego",
                 min_ttc_s=0.0, min_gap_m=0.0, forced_braking_mps2=0.0)
    assert judge(Criteria(), crash) == ["collision (collision with lead, fault ego)"]
    assert judge(Criteria(), dict(row, min_ttc_s=2.0, forced_braking_mps2=0.0, distance=10.0)) == \
        ["progress 10.0 m below 50 m"]
