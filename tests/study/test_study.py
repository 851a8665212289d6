"""The study pipeline, --quick: every figure, Table I and the report, locally and on a local Ray
instance; an interrupted experiment resumes."""

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest
import yaml

from highway_sumo.config import load_experiment_config
from highway_sumo.study.study import run_experiment

REPO = Path(__file__).resolve().parents[2]
FIGURES = ["fig5_normalised_reward.png", "fig6_speed_distance.png", "fig7_collisions.png", "fig8_actions.png",
           "fig9_td_error.png", "fig10_accumulated_reward.png", "fig11_test_reward.png",
           "fig12_car_following.png", "fig13_collision.png"]


@pytest.fixture
def experiment_yaml(tmp_path):
    def _write(episodes=6):
        data = {
            "name": "tiny",
            "methods": {m: str(REPO / "configs" / "agent" / f"{m}.yaml") for m in ("dqn", "ddqn")},
            "seeds": [0, 1], "test_episodes": 2, "parallel_jobs": 2,
            "adaptability": {"traffic": {"vehicles": 36}},
            "quick": {"episodes": episodes, "seeds": [0], "test_episodes": 2, "episode_s": 8.0},
        }
        path = tmp_path / "experiment.yaml"
        path.write_text(yaml.safe_dump(data))
        return path

    return _write


def _check_outputs(out: Path, featured_may_be_missing: bool = False, episode_s: float = 8.0):
    report = (out / "report.md").read_text()
    for name in FIGURES:
        if featured_may_be_missing and name.startswith(("fig12", "fig13")) and not (out / "figures" / name).exists():
            assert ("Fig. 12: no" if name.startswith("fig12") else "Fig. 13: no") in report
            continue
        assert (out / "figures" / name).stat().st_size > 5000, name
    table = pd.read_csv(out / "table1.csv")
    assert set(table["method"]) == {"dqn", "ddqn"} and (table["training_time_s"] > 0).all()
    results = pd.read_csv(out / "test_results.csv")
    assert set(results["method"]) == {"reference", "dqn", "ddqn"}
    assert set(results["scenario"]) == {"paper", "adaptability"}
    for needle in ("## Test results", "## Table I", "8 h", "6 h", "27.89", "26.56", "beyond the paper", f"progress in {episode_s:g} s", "Wilson"):
        assert needle in report


def test_quick_pipeline_locally(experiment_yaml, tmp_path):
    experiment, methods = load_experiment_config(experiment_yaml())
    log = []
    run_experiment(experiment, methods, tmp_path / "out", quick=True, log=log.append)
    _check_outputs(tmp_path / "out")
    # labelled with the quick settings, and no claim judged on 6 episodes of 8 s
    report = (tmp_path / "out" / "report.md").read_text()
    assert "A quick run (6 training episodes of 8 s, 2 test seeds)" in report
    verdicts = [line.rsplit("|", 2)[-2].strip() for line in report.splitlines() if line.startswith("| ") and
                "claim" not in line and "---" not in line and line.count("|") == 4]
    assert verdicts and set(verdicts) == {"not judged (quick run)"}
    # the reference and every method met the very same test seeds
    seeds = {m: list(pd.read_csv(p / "episodes.csv")["seed"]) for m, p in (
        ("reference", tmp_path / "out/reference/eval_paper"), ("dqn", tmp_path / "out/runs/dqn_seed0/eval_paper"))}
    assert seeds["reference"] == seeds["dqn"]
    # a second start reuses everything
    again = []
    run_experiment(experiment, methods, tmp_path / "out", quick=True, log=again.append)
    assert again and all(line.endswith("reused") for line in again)


def test_quick_pipeline_on_a_local_ray_instance(experiment_yaml, tmp_path):
    ray = pytest.importorskip("ray")
    experiment, methods = load_experiment_config(experiment_yaml())
    try:
        run_experiment(experiment, methods, tmp_path / "out", quick=True, ray_address="local", log=lambda _: None)
    finally:
        ray.shutdown()
    _check_outputs(tmp_path / "out")


def test_an_interrupted_experiment_resumes(experiment_yaml, tmp_path):
    path = experiment_yaml(episodes=30)
    out = tmp_path / "out"
    proc = subprocess.Popen([sys.executable, "-m", "highway_sumo.cli", "experiment", str(path), "--quick",
                             "--out", str(out)], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            start_new_session=True)
    try:
        deadline = time.time() + 180
        while not all((out / "runs" / f"{m}_seed0" / "checkpoint.pt").exists() for m in ("dqn", "ddqn")):
            assert time.time() < deadline and proc.poll() is None, "the experiment made no progress"
            time.sleep(0.2)
    finally:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
    assert not (out / "report.md").exists()
    experiment, methods = load_experiment_config(path)
    lines = []
    run_experiment(experiment, methods, out, quick=True, log=lines.append)
    assert any(line.endswith("resumed") for line in lines)
    for m in ("dqn", "ddqn"):
        metrics = pd.read_csv(out / "runs" / f"{m}_seed0" / "metrics.csv")
        assert list(metrics["episode"]) == list(range(1, 31))
    _check_outputs(out, featured_may_be_missing=True)  # 30 episodes may teach an agent not to crash twice


def test_stops_colliding_is_the_episode_after_the_last_collision():
    from highway_sumo.analysis.claims import stops_colliding

    assert stops_colliding(pd.DataFrame({"collision": [True, False, True, False, False]})) == 3
    assert stops_colliding(pd.DataFrame({"collision": [False, False]})) == 0
    assert stops_colliding(pd.DataFrame({"collision": [False, True]})) is None  # still colliding at the end


def test_a_study_reuses_only_a_run_of_its_own_configuration(agent_yaml, tmp_path):
    from highway_sumo.config import load_agent_config
    from highway_sumo.study.study import train_job
    from highway_sumo.training.run_files import RunFolderError

    agent, env = load_agent_config(agent_yaml())
    out = str(tmp_path / "run")
    data = lambda a: (a.model_dump(mode="json"), env.model_dump(mode="json"), out)  # noqa: E731
    assert train_job(*data(agent)).endswith("trained")
    assert train_job(*data(agent)).endswith("reused")
    longer = agent.model_copy(update={"training": agent.training.model_copy(update={"episodes": 8})})
    assert train_job(*data(longer)).endswith("resumed")
    assert len(pd.read_csv(Path(out) / "metrics.csv")) == 8
    other = agent.model_copy(update={"dqn": agent.dqn.model_copy(update={"gamma": 0.5})})
    with pytest.raises(RunFolderError, match="holds a run of another configuration than this experiment's smoke"):
        train_job(*data(other))


def test_quick_scales_the_model_selection_down(tmp_path):
    """--quick: the best experiment's selection drives a few validation (and check) episodes, not 100."""
    from highway_sumo.study.study import StudyPlan

    experiment, methods = load_experiment_config("best")
    full = StudyPlan(experiment, methods, tmp_path, quick=False).agent("ddqn_best", 0).training.validation
    quick = StudyPlan(experiment, methods, tmp_path, quick=True).agent("ddqn_best", 0).training
    assert (full.episodes, full.check_episodes, full.ensemble) == (100, 100, 5)
    assert quick.validation.episodes == quick.validation.check_episodes == experiment.quick.test_episodes
    assert quick.validation.every_episodes == 5 and quick.validation.ensemble == 5
    assert quick.episodes == experiment.quick.episodes
