"""The benchmark's tasks, its random-traffic judge, the frontier planner's plans and the benchmark command, on
real SUMO: short tasks written into the test's folder (a few simulated seconds each)."""

from __future__ import annotations

import math

import pandas as pd
import pytest
import yaml

from highway_sumo.agents.lookahead import LANE_CHANGES, LookaheadSettings, _Outcome, choose_outcome, plans
from highway_sumo.analysis.benchmark import frontier_per_seed, headroom_row
from highway_sumo.cli import main
from highway_sumo.config.task import load_task, task_digest, task_names
from highway_sumo.env.actions import MetaAction
from highway_sumo.errors import ConfigError
from highway_sumo.evaluation.evaluate import evaluate
from highway_sumo.rollout.episode_judge import violations
from highway_sumo.rollout.following_distance import r157_time_gap_s, short_gap_share

SHORT_TASK = {
    "description": "a short paper highway",
    "env": "paper",
    "episode_s": 20.0,
    "progress": "distance",
    "frontier": {"horizon_s": 3.0, "lane_change_times_s": [0.0, 1.0], "replan_every_s": 2.0},
    "tuned_reference": {"time_headway_s": 1.7},
}


@pytest.fixture
def short_task(tmp_path):
    def write(**changes) -> str:
        path = tmp_path / f"short{len(list(tmp_path.glob('short*.yaml')))}.yaml"
        path.write_text(yaml.safe_dump({**SHORT_TASK, **changes}))
        return str(path)

    return write


def test_the_shipped_tasks_load_and_differ():
    names = task_names()
    assert len(names) >= 5 and "paper" in names
    digests = {task_digest(load_task(name)) for name in names}
    assert len(digests) == len(names)
    for name in names:
        task = load_task(name)
        seeds = task.seeds.development_seeds()
        assert len(seeds) == 50 and seeds[0] >= 1_000_000_000
        assert task.seeds.confirmatory_seeds()[0] >= 1_250_000_000


def test_bad_tasks_say_the_file_and_the_key(tmp_path, short_task):
    with pytest.raises(ConfigError, match="judge.min_ttc: unknown key|min_ttc"):
        load_task(short_task(judge={"min_ttc": 1.0}))
    with pytest.raises(ConfigError, match="did you mean paper"):
        load_task("papr")
    with pytest.raises(ConfigError, match="lane_change_times_s 5"):
        load_task(short_task(frontier={"horizon_s": 4.0, "lane_change_times_s": [5.0]}))
    with pytest.raises(ConfigError, match="task short.*traffic.vehicle"):
        load_task(short_task(env_overrides={"traffic.vehicle": 3}))


def test_r157s_following_distance_and_the_share_of_short_gaps():
    assert r157_time_gap_s(2.0) == pytest.approx(1.0)  # 7.2 km/h
    assert r157_time_gap_s(50 / 3.6) == pytest.approx(1.5)
    assert r157_time_gap_s(30.0) == pytest.approx(1.6)  # held above 60 km/h
    reset = {"time_headway_s": math.inf, "speed": 25.0}
    close = [reset] + [{"time_headway_s": 0.5, "speed": 25.0}] * 4
    assert short_gap_share(close) == 1.0  # a tailgater
    opening = [reset] + [{"time_headway_s": 0.5 + 0.2 * k, "speed": 25.0} for k in range(4)]
    assert short_gap_share(opening) == 0.25  # cut in on, falling back: only the first decision counts
    assert short_gap_share([reset] + [{"time_headway_s": 0.5, "speed": 1.0}] * 3) == 0.0  # at a standstill


def test_the_traffic_behind_is_judged_against_the_reference_on_the_same_seed():
    judge = load_task("paper").judge
    summary = {"collision": False, "stranded": False, "collision_type": "", "collision_partner": ""}
    measured = {"min_ttc_s": 5.0, "min_gap_m": 9.0, "forced_braking_mps2": 0.0, "rear_braking_mps2": 4.0,
                "min_rear_ttc_s": 3.0, "max_jerk_mps3": 5.0, "fault": "", "lane_changes_per_min": 1.0,
                "short_gap_share": 0.0, "progress": 1000.0}
    assert [v.criterion for v in violations(judge, summary, measured)] == ["max_rear_braking_mps2"]
    jam = {"progress": 1100.0, "rear_braking_mps2": 4.5, "min_rear_ttc_s": 2.0}  # everyone brakes there
    assert violations(judge, summary, measured, jam) == []
    crawling = {**measured, "progress": 500.0}
    assert [v.criterion for v in violations(judge, summary, crawling, jam)] == ["min_progress_ratio"]


def test_evaluate_on_a_task_judges_every_episode_and_degenerate_drivers_fail(short_task, tmp_path):
    task = short_task()
    rows = {}
    for policy in ("reference", "tuned_reference", "brake", "crawl", "idle"):
        evaluate(policy, episodes=2, out_dir=tmp_path / policy, task=task)
        rows[policy] = pd.read_csv(tmp_path / policy / "episodes.csv")
    assert {"task", "progress", "passed", "reasons", "short_gap_share"} <= set(rows["reference"].columns)
    assert rows["reference"]["passed"].all(), rows["reference"]["reasons"].tolist()
    assert list(rows["reference"]["seed"]) == [1_000_000_000, 1_000_000_001]  # the task's development seeds
    for degenerate in ("brake", "crawl"):
        assert not rows[degenerate]["passed"].any(), degenerate
        assert rows[degenerate]["reasons"].str.contains("reference's").all()
    # a tailgater: the paper's tuned parameters follow at 0.9 s, under R157's 1.6 s at speed
    tailgater = short_task(tuned_reference={"time_headway_s": 0.5, "min_gap_m": 2.0, "desired_speed_mps": 38.0})
    evaluate("tuned_reference", episodes=2, out_dir=tmp_path / "tailgater", task=tailgater)
    judged = pd.read_csv(tmp_path / "tailgater" / "episodes.csv")
    assert judged["reasons"].str.contains("R157").all(), judged["reasons"].tolist()


def test_tuned_reference_needs_the_task_tuned_and_a_task_brings_its_own_road(short_task, tmp_path):
    with pytest.raises(ConfigError, match="no tuned_reference yet"):
        evaluate("tuned_reference", episodes=1, out_dir=tmp_path / "t", task=short_task(tuned_reference=None))
    with pytest.raises(ConfigError, match="give --task or --config"):
        evaluate("reference", episodes=1, out_dir=tmp_path / "r", task=short_task(), env_config="dense")


def test_the_frontier_plans_hold_the_speed_or_change_lane_at_each_time():
    s = LookaheadSettings(horizon_s=6.0, lane_change_times_s=(0.0, 2.0, 4.0), lane_change_interval_s=10.0)
    everything = [int(a) for a in MetaAction]
    searched = plans(everything, s, 1.0, since_lane_change_s=math.inf)
    assert len(searched) == 3 + 2 * 3 and all(len(p) == 6 for p in searched)
    assert (3, 3, 0, 3, 3, 3) in searched and (2, 3, 3, 3, 3, 3) in searched
    # 7 s after the last change: the one at 4 s comes 11 s after it, the one at 2 s too soon; one now is left to
    # choose_outcome, which keeps the first action within the interval out
    recent = plans(everything, s, 1.0, since_lane_change_s=7.0)
    assert {p.index(a) for p in recent for a in LANE_CHANGES if a in p} == {0, 4}
    twice = plans(everything, LookaheadSettings(horizon_s=16.0, lane_change_times_s=(0.0,), repeat_lane_change=True),
                  1.0, math.inf)
    assert sum(1 for p in twice if p.count(int(MetaAction.LANE_RIGHT)) == 2) == 1
    assert plans([1, 3], LookaheadSettings(), 1.0, math.inf) == [tuple([1] + [3] * 7), tuple([3] * 8)]  # look-ahead


def test_a_criterion_every_plan_violates_does_not_tell_the_plans_apart():
    s = LookaheadSettings(lane_change_times_s=(0.0,), lane_change_gain_m=2.0)

    def outcome(plan, distance, violated):
        return _Outcome(plan[0], len(violated), False, math.inf, distance, plan, frozenset(violated))

    jam = [outcome((3, 3), 100.0, {"rear_braking"}), outcome((0, 3), 130.0, {"rear_braking"}),
           outcome((4, 3), 80.0, {"rear_braking", "min_ttc_s"})]
    assert choose_outcome(jam, s, True).plan == (0, 3)
    assert choose_outcome(jam, LookaheadSettings(), True).plan == (0, 3)  # the look-ahead's rule: fewest, then ttc


def test_the_frontier_estimate_is_the_best_judged_progress_of_each_seed():
    def table(progress, passed):
        return pd.DataFrame({"seed": [1, 2, 3], "progress": progress, "passed": passed})

    tables = {"frontier": table([110.0, 90.0, 50.0], [True, True, False]),
              "tuned_reference": table([100.0, 100.0, 60.0], [True, True, False]),
              "idle_layer": table([120.0, 80.0, 70.0], [False, True, False]),
              "crawl": table([50.0, 50.0, 50.0], [True, True, True])}
    assert list(frontier_per_seed(tables)) == [110.0, 100.0, 50.0]  # seed 3: nothing passed, the planner's
    from highway_sumo.config.task import TaskConfig

    row = headroom_row(TaskConfig(name="t", description="", env="paper"), tables)
    assert row["best_rival"] == "tuned_reference"  # idle_layer passes less often than tuned_reference
    assert row["headroom"] == pytest.approx(0.0) and row["flat"]


def test_benchmark_lists_the_tasks_and_writes_a_row_a_task_the_same_with_two_workers_or_on_ray(short_task, tmp_path,
                                                                                                 capsys):
    ray = pytest.importorskip("ray")
    assert main(["benchmark", "--list"]) == 0
    listed = capsys.readouterr().out.splitlines()
    assert len(listed) >= 5 and listed[0].split()[0] in task_names()
    tasks = [short_task(episode_s=8.0), short_task(episode_s=5.0)]  # two at once on Ray
    tables = []
    for run in (["--workers", "1"], ["--workers", "2"], ["--workers", "2", "--ray", "local"]):
        out = tmp_path / f"bench{len(tables)}"
        try:
            assert main(["benchmark", "--policy", "idle_layer", "--tasks", *tasks, "--episodes", "2", *run,
                         "--out", str(out), "--baselines", str(tmp_path / f"baselines{len(tables)}"),
                         "--no-progress"]) == 0
        finally:
            ray.shutdown()  # the local cluster of --ray local (none otherwise)
        tables.append(pd.read_csv(out / "benchmark.csv"))
        assert (out / "leaderboard.md").exists() and (out / "benchmark.png").stat().st_size > 1000
    pd.testing.assert_frame_equal(tables[0], tables[1])
    pd.testing.assert_frame_equal(tables[0], tables[2])
    assert list(tables[0]["task"]) == [load_task(t).name for t in tasks]
    assert {"progress", "pass_rate", "collisions", "vs_tuned", "vs_frontier", "share_of_headroom"} <= set(tables[0])


def test_benchmark_refuses_bad_input_before_any_episode(tmp_path, capsys):
    assert main(["benchmark", "--policy", "idle_layer", "--tasks", "papr", "--out", str(tmp_path / "b")]) == 2
    assert "did you mean paper" in capsys.readouterr().err
    assert main(["benchmark", "--out", str(tmp_path / "b")]) == 2
    assert "--list" in capsys.readouterr().err
    assert main(["benchmark", "--policy", "idle_layer", "--tasks", "paper", "--episodes", "51",
                 "--out", str(tmp_path / "b")]) == 2
    assert "50 development seeds" in capsys.readouterr().err


def test_train_on_a_task_takes_its_road_and_keeps_the_agents_view(short_task, tmp_path, agent_yaml):
    from highway_sumo.training.run_files import RunFolder

    task = short_task(env="merge_from_ramp", episode_s=6.0)
    out = tmp_path / "run"
    assert main(["train", "--config", str(agent_yaml()), "--task", task, "--episodes", "2", "--out", str(out),
                 "--no-progress"]) == 0
    _, env = RunFolder(out).read_config()
    assert (env.road.network, env.simulation.episode_s) == ("merge", 6.0)
    assert env.observation.layout == "nearest"  # the agent's own


def test_scenarios_on_a_task_judge_the_families_on_r157s_following_distance_too(short_task, tmp_path):
    from highway_sumo.evaluation.scenarios import run_scenarios

    tailgater = short_task(tuned_reference={"time_headway_s": 0.5, "min_gap_m": 2.0, "desired_speed_mps": 38.0})
    _, judged = run_scenarios(["tuned_reference"], ["mixed_speeds"], samples=1, out_dir=None, task=tailgater)
    assert not judged["passed"].any() and "R157" in judged["reasons"].iloc[0]
    _, plain = run_scenarios(["reference"], ["mixed_speeds"], samples=1, out_dir=None, task=tailgater)
    assert plain["passed"].all() and plain["short_gap_share"].iloc[0] == 0.0
    with pytest.raises(ConfigError, match="scripted on the straight"):
        run_scenarios(["reference"], ["cut_in"], samples=1, out_dir=None, task=short_task(env="exit"))


def test_a_confirmatory_look_on_a_task_takes_its_confirmatory_seeds_and_is_recorded(short_task, tmp_path):
    ledger = tmp_path / "ledger.csv"
    task = short_task(episode_s=4.0, seeds={"confirmatory_first": 1_250_500_000})
    evaluate("reference", episodes=2, out_dir=tmp_path / "c", task=task, confirmatory=True, ledger=ledger)
    assert list(pd.read_csv(tmp_path / "c" / "episodes.csv")["seed"]) == [1_250_500_000, 1_250_500_001]
    row = pd.read_csv(ledger).iloc[-1]
    assert row["command"] == f"evaluate --task {load_task(task).name}" and "judge passed" in row["result"]


def test_on_the_measured_suite_no_blind_or_degenerate_driver_beats_tuned_reference_while_passing():
    """The negative control of the benchmark's own numbers (docs/results/benchmark/rows.csv, 50 development seeds a
    task): a blind control or crawl that passed the judge as often as tuned_reference and drove further would
    mean a task where deciding does not matter, or a judge that lets a driver through for nothing."""
    from pathlib import Path

    rows = pd.read_csv(Path(__file__).resolve().parents[2] / "docs" / "results" / "benchmark" / "rows.csv")
    assert set(rows["task"]) == set(task_names())
    for task, table in rows.groupby("task"):
        mine = table.set_index("driver")
        tuned = mine.loc["tuned_reference"]
        for driver in ("idle_layer", "timer_layer", "crawl"):
            row = mine.loc[driver]
            assert row["pass_rate"] < tuned["pass_rate"] or row["progress"] <= tuned["progress"], (task, driver)
