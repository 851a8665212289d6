"""Critical scenarios end to end: every family with the reference and the shipped trained policy."""

from pathlib import Path

import pandas as pd
import pytest

from highway_sumo.env.scenarios import Criteria, load_scenarios
from highway_sumo.rollout.samples import judge
from highway_sumo.errors import ConfigError
from highway_sumo.evaluation.scenarios import check_policy, rejudge, run_scenarios
from highway_sumo.sim.fcd import read_fcd

BEST = Path(__file__).resolve().parents[2] / "models" / "best"


def test_every_family_with_the_reference_and_a_trained_policy(tmp_path):
    families, samples = run_scenarios(["reference", BEST], samples=1, out_dir=tmp_path)
    names = {s.name for s in load_scenarios()}
    assert set(families["scenario"]) == names and len(families) == 2 * len(names)
    on_disk = pd.read_csv(tmp_path / "families.csv")
    assert list(on_disk["scenario"]) == list(families["scenario"])
    assert len(pd.read_csv(tmp_path / "samples.csv")) == 2 * len(names)
    # a measure a family reports but does not judge is said to be so: cut_in's TTC is the cutter's doing
    not_judged = families.set_index(["policy", "scenario"])["not_judged"]
    assert "worst_min_ttc_s" in not_judged["reference", "cut_in"].split()
    assert "worst_min_ttc_s" not in not_judged["reference", "queue_end"].split()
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
    """A stopped car 60 m ahead of an ego at 30 m/s: R157's driver perceives it (0.4 s), reacts (0.75 s) and
    builds its braking up to 7.6 m/s2 in 0.6 s: over 100 m, so the competent driver collides too and the
    sample is marked unavoidable."""
    scenario = tmp_path / "close_stop.yaml"
    scenario.write_text("family: stopped_vehicle\nduration_s: 10.0\nparameters:\n  ego_speed_mps: [30.0, 30.0]\n"
                        "  distance_m: [60.0, 60.0]\n  neighbours: {choices: [0]}\n")
    families, samples = run_scenarios(["idle"], [str(scenario)], samples=1, out_dir=None)
    assert samples["collision"].all() and not samples["avoidable"].any()
    assert families["unavoidable_collisions"].iloc[0] == 1 and families["ego_fault_collisions"].iloc[0] == 1
    # 120 m ahead it stops in time: the same collision of idle counts against it
    scenario.write_text(scenario.read_text().replace("[60.0, 60.0]", "[120.0, 120.0]"))
    families, samples = run_scenarios(["idle"], [str(scenario)], samples=1, out_dir=None)
    assert samples["collision"].all() and samples["avoidable"].all()
    assert families["unavoidable_collisions"].iloc[0] == 0


def test_check_policy_holds_a_policy_to_a_bar():
    check_policy("reference", ["stopped_vehicle"], samples=2, min_pass_rate=1.0)
    with pytest.raises(AssertionError, match="stopped_vehicle: passed 0/2.*sample 0: collision"):
        check_policy("idle", ["stopped_vehicle"], samples=2, not_worse_than="reference")


def test_the_criteria():
    row = {"collision": False, "collision_type": "", "collision_partner": "", "fault": "", "min_ttc_s": 0.8,
           "min_gap_m": 5.0, "forced_braking_mps2": 4.0, "ego_max_braking_mps2": 5.0, "distance": 300.0,
           "rear_braking_mps2": 1.0, "min_rear_ttc_s": 5.0, "lane_changes": 1, "max_jerk_mps3": 10.0}
    baseline = {"distance": 320.0, "rear_braking_mps2": 2.0, "min_rear_ttc_s": 8.0, "collision": False}
    assert judge(Criteria(), row, baseline) == ["time to collision 0.80 s below 1 s",
                                                "forced braking 4.00 m/s2 above 3"]
    assert judge(Criteria(min_ttc_s=None, max_forced_braking_mps2=None), row, baseline) == []
    crash = dict(row, collision=True, collision_type="collision", collision_partner="lead", fault="ego",
                 min_ttc_s=0.0, min_gap_m=0.0, forced_braking_mps2=0.0, distance=10.0)
    assert judge(Criteria(), crash, baseline) == ["collision (collision with lead, fault ego)"]
    safe = dict(row, min_ttc_s=2.0, forced_braking_mps2=0.0)
    # progress against the competent driver's on the same sample, not a flat bar
    assert judge(Criteria(), dict(safe, distance=280.0), baseline) == \
        ["progress 280.0 m below 0.9 x the competent driver's 320.0 m"]
    assert judge(Criteria(), dict(safe, distance=10.0), dict(baseline, distance=10.5)) == []  # a queue stops everyone
    assert judge(Criteria(min_progress_m=50.0), dict(safe, distance=10.0), dict(baseline, distance=10.5)) == \
        ["progress 10.0 m below 50 m"]
    # the car behind: braking asked of it beyond 3 m/s2 fails, unless the competent driver asked as much
    assert judge(Criteria(), dict(safe, rear_braking_mps2=4.0), baseline) == \
        ["braking asked of the car behind 4.00 m/s2 above 3 (the competent driver's: 2.00)"]
    assert judge(Criteria(), dict(safe, rear_braking_mps2=4.0), dict(baseline, rear_braking_mps2=6.0)) == []
    assert judge(Criteria(), dict(safe, min_rear_ttc_s=0.5), baseline) == \
        ["rear time to collision 0.50 s below 1 s (the competent driver's: 8.00)"]
    assert judge(Criteria(), dict(safe, min_rear_ttc_s=0.5), dict(baseline, min_rear_ttc_s=0.4)) == []
    # where the competent driver collided (cut short, it asked nothing of the car behind), braking hard has a cause
    collided = dict(baseline, collision=True, distance=40.0, rear_braking_mps2=0.0, min_rear_ttc_s=float("inf"))
    assert judge(Criteria(), dict(safe, rear_braking_mps2=6.0, min_rear_ttc_s=0.5), collided) == []
    # comfort, where a family bounds it
    assert judge(Criteria(), dict(safe, lane_changes=5), baseline) == []
    assert judge(Criteria(max_lane_changes=2, max_jerk_mps3=8.0), dict(safe, lane_changes=5), baseline) == \
        ["5 lane changes, more than 2", "jerk 10.0 m/s3 above 8"]


def test_a_samples_table_is_re_judged_from_its_measures(tmp_path):
    _, samples = run_scenarios(["reference", "brake"], ["cut_in"], samples=2, out_dir=tmp_path)
    table = pd.read_csv(tmp_path / "samples.csv")
    again = rejudge(table)
    assert list(again.columns) == list(table.columns)
    assert list(again["passed"]) == list(samples["passed"]) and list(again["reasons"].fillna("")) == \
        list(samples["reasons"])
    # a bar moved: the verdicts follow it, with no SUMO run
    lenient = tmp_path / "lenient_cut_in.yaml"
    lenient.write_text((Path(__file__).resolve().parents[2] / "configs" / "scenarios" / "cut_in.yaml").read_text()
                       + "  min_progress_ratio: 0.0\n  max_rear_braking_mps2: null\n  min_rear_ttc_s: null\n")
    assert rejudge(table.assign(scenario="lenient_cut_in"), [str(lenient)])["passed"].all()
    with pytest.raises(ConfigError, match="cannot be re-judged: it lacks competent_collision"):
        rejudge(table.drop(columns="competent_collision"))
