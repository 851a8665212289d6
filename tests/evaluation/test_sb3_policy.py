"""A Stable-Baselines3 model as a policy of evaluate and benchmark (agents/sb3_policy.py), in real SUMO: tiny
models trained here for a few steps (behaviour, not skill)."""

from __future__ import annotations

import zipfile

import gymnasium as gym
import pandas as pd
import pytest

import highway_sumo  # noqa: F401  (registers HighwaySumo-v0)
from highway_sumo.agents.sb3_policy import sb3_algorithm
from highway_sumo.cli import main
from highway_sumo.errors import ConfigError
from highway_sumo.evaluation.evaluate import evaluate

pytest.importorskip("sb3_contrib")
SHORT = {"simulation.episode_s": 5.0, "traffic.vehicles": 4}


@pytest.fixture(scope="module")
def models(tmp_path_factory):
    from sb3_contrib import MaskablePPO, QRDQN

    folder = tmp_path_factory.mktemp("sb3")
    env = gym.make("HighwaySumo-v0", **SHORT)
    try:
        ppo = MaskablePPO("MlpPolicy", env, n_steps=16, batch_size=16, seed=0, verbose=0).learn(16)
        ppo.save(folder / "maskable_ppo.zip")
        qrdqn = QRDQN("MlpPolicy", env, learning_starts=0, buffer_size=100, seed=0, verbose=0).learn(16)
        qrdqn.save(folder / "qrdqn.zip")
    finally:
        env.close()
    return folder


def test_the_algorithm_is_found_from_the_model_itself(models):
    from sb3_contrib import MaskablePPO, QRDQN

    assert sb3_algorithm(models / "maskable_ppo.zip") is MaskablePPO
    assert sb3_algorithm(models / "qrdqn.zip") is QRDQN


def test_evaluate_drives_an_sb3_model_the_same_with_two_workers(models, tmp_path):
    tables = []
    for workers in (1, 2):
        out = tmp_path / f"eval{workers}"
        assert main(["evaluate", "--policy", str(models / "maskable_ppo.zip"), "--episodes", "2", "--workers",
                     str(workers), "--out", str(out), "--no-progress",
                     *[f"--set={k}={v}" for k, v in SHORT.items()]]) == 0
        tables.append(pd.read_csv(out / "episodes.csv"))
    pd.testing.assert_frame_equal(tables[0], tables[1])
    assert list(tables[0]["policy"]) == ["maskable_ppo"] * 2 and tables[0]["steps"].min() > 0


def test_an_sb3_model_is_benchmarked_on_a_task(models, tmp_path):
    task = tmp_path / "short.yaml"
    task.write_text("description: a short paper highway\nenv: paper\nepisode_s: 5.0\nprogress: distance\n"
                    "env_overrides: {traffic.vehicles: 4}\n"
                    "frontier: {horizon_s: 2.0, lane_change_times_s: [0.0], replan_every_s: 2.0}\n"
                    "tuned_reference: {}\n")
    out = tmp_path / "bench"
    assert main(["benchmark", "--policy", str(models / "qrdqn.zip"), "--tasks", str(task), "--episodes", "2",
                 "--out", str(out), "--baselines", str(tmp_path / "baselines"), "--no-progress"]) == 0
    row = pd.read_csv(out / "benchmark.csv").iloc[0]
    assert row["task"] == "short" and row["episodes"] == 2 and 0 <= row["pass_rate"] <= 1


def test_a_bad_sb3_model_is_refused_in_one_line(models, tmp_path, capsys):
    not_a_model = tmp_path / "notes.zip"
    with zipfile.ZipFile(not_a_model, "w") as archive:
        archive.writestr("readme.txt", "hello")
    assert main(["evaluate", "--policy", str(not_a_model), "--episodes", "1", "--out", str(tmp_path / "e")]) == 2
    assert "not an SB3 model" in capsys.readouterr().err
    assert main(["evaluate", "--policy", str(tmp_path / "missing.zip"), "--episodes", "1",
                 "--out", str(tmp_path / "e")]) == 2
    assert "no such SB3 model file" in capsys.readouterr().err
    with pytest.raises(ConfigError, match="observes shape"):  # trained on 5 rows of cars, driven with 8
        evaluate(str(models / "maskable_ppo.zip"), episodes=1, out_dir=tmp_path / "e2",
                 env_overrides={**SHORT, "observation.vehicles": 8})
