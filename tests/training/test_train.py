"""Training: a smoke run writes metrics, checkpoint and model; resume; determinism; kills."""

import json
import multiprocessing
import os
import signal
import subprocess
import sys
import time

import pandas as pd
import pytest
import torch

from highway_sumo.config import load_agent_config
from highway_sumo.seeds import TEST_SEED_BASE
from highway_sumo.errors import ConfigError
from highway_sumo.evaluation.evaluate import evaluate
from highway_sumo.training.collector_start import CollectorStartError, start_within
from highway_sumo.training.run_files import RunFolder, RunFolderError
from highway_sumo.training.episode_rows import METRIC_COLUMNS
from highway_sumo.training.train import train


def test_smoke_training_writes_metrics_checkpoint_and_model(agent_yaml, tmp_path):
    agent, env = load_agent_config(agent_yaml())
    run = train(agent, env, tmp_path / "run", progress=False)
    metrics = pd.read_csv(run.metrics)
    assert list(metrics.columns) == METRIC_COLUMNS
    assert list(metrics["episode"]) == [1, 2, 3, 4, 5, 6]
    assert list(metrics["seed"]) == [3_000_000 + k for k in range(6)]  # run seed 3: seeds 3e6, 3e6 + 1, ...
    assert (metrics["steps"] >= 1).all() and (metrics["steps"] <= 15).all()
    assert metrics["epsilon"].is_monotonic_decreasing
    action_counts = metrics[[c for c in METRIC_COLUMNS if c.startswith("n_")]].sum(axis=1)
    assert (action_counts == metrics["steps"]).all()
    state = torch.load(run.checkpoint, weights_only=False)
    assert state["episodes"] == 6 and state["updates"] > 0
    assert "actor" in torch.load(run.model, weights_only=False)
    saved_agent, saved_env = run.read_config()
    assert saved_agent == agent and saved_env == env


def test_a_stranding_on_a_network_is_recorded_in_the_metrics(agent_yaml, tmp_path):
    # the ego starts in the left lane of the exit network, which leads past the exit: the first episode
    # (random actions) ends stranded at the end of the deceleration lane, as the env's info says
    agent, env = load_agent_config(agent_yaml(
        env={"config": "exit", "overrides": {"ego": {"start_lane": 2, "longitudinal_safety": "idm"},
                                             "traffic": {"warmup_s": 20.0}}},
        dqn={"mask_actions": True}, training={"episodes": 2}))
    metrics = pd.read_csv(train(agent, env, tmp_path / "run", progress=False).metrics)
    assert list(metrics["stranded"]) == [True, False]
    assert not (metrics["stranded"] & (metrics["arrived"] | metrics["collision"])).any()


@pytest.mark.parametrize("workers", [1, 2])
def test_async_collection_trains_the_same_seed_stream(agent_yaml, tmp_path, workers):
    # A collector process steps the env(s) while this one learns; the episodes and their seeds are
    # the same as in sync collection (what the policy did in them is not: it depends on timing).
    agent, env = load_agent_config(agent_yaml(training={"collection": "async", "workers": workers}))
    run = train(agent, env, tmp_path / "run", progress=False)
    metrics = pd.read_csv(run.metrics)
    assert list(metrics["episode"]) == [1, 2, 3, 4, 5, 6]
    seeds = [3_000_000 + k for k in range(6)] if workers == 1 else None
    assert seeds is None or list(metrics["seed"]) == seeds
    assert set(metrics["worker"]) <= set(range(workers))
    assert torch.load(run.checkpoint, weights_only=False)["updates"] > 0
    assert metrics["epsilon"].is_monotonic_decreasing


def test_an_async_collector_that_does_not_start_in_time_is_killed_and_named(agent_yaml, tmp_path):
    # 10 ms is less than any start takes (the collector process starts a SUMO): both tries miss the
    # deadline, their processes are killed, and the run stops with one error naming the key.
    agent, env = load_agent_config(agent_yaml(training={"collection": "async", "collector_start_timeout_s": 0.01}))
    with pytest.raises(CollectorStartError, match="training.collector_start_timeout_s"):
        train(agent, env, tmp_path / "run", progress=False)
    assert not multiprocessing.active_children()


def test_a_start_that_hangs_once_is_killed_and_tried_again():
    started = []

    def build():
        process = multiprocessing.Process(target=time.sleep, args=(120,))
        process.start()
        started.append(process)
        if len(started) == 1:
            process.join()  # hangs until the deadline kills the process
            raise RuntimeError("worker closed its pipe")  # what torchrl raises then
        return process

    ready = start_within(build, 1.0, shutdown=lambda p: p.kill())
    try:
        assert ready is started[1] and ready.is_alive() and started[0].exitcode == -signal.SIGKILL
    finally:
        ready.kill()
        ready.join()


def test_device_auto_trains_on_what_torch_finds_and_a_missing_gpu_is_named(agent_yaml, tmp_path):
    agent, env = load_agent_config(agent_yaml(training={"device": "auto"}))
    run = train(agent, env, tmp_path / "run", progress=False)
    expected = "cuda" if torch.cuda.is_available() else "cpu"
    assert json.loads(run.summary.read_text())["device"].startswith(expected)
    if not torch.cuda.is_available():
        gpu, _ = load_agent_config(agent_yaml(training={"device": "cuda"}))
        with pytest.raises(ConfigError, match="training.device: 'cuda', but torch finds no CUDA device"):
            train(gpu, env, tmp_path / "gpu", progress=False)
        assert not (tmp_path / "gpu" / "metrics.csv").exists()
    with pytest.raises(ConfigError, match="training.device"):
        load_agent_config(agent_yaml(training={"device": "gpu"}))


def test_resume_continues_from_the_last_checkpoint(agent_yaml, tmp_path):
    agent, env = load_agent_config(agent_yaml())
    train(agent, env, tmp_path / "run", progress=False)
    with pytest.raises(RunFolderError, match="already holds a finished run: pass --resume .* --overwrite"):
        train(agent, env, tmp_path / "run", progress=False)
    longer, _ = load_agent_config(agent_yaml(), **{"training.episodes": 9})
    run = train(longer, env, tmp_path / "run", resume=True, progress=False)
    metrics = pd.read_csv(run.metrics)
    assert list(metrics["episode"]) == list(range(1, 10))
    assert list(metrics["seed"]) == [3_000_000 + k for k in range(9)]  # the seed stream goes on where it stopped
    assert (metrics["frames"].diff().dropna() >= 0).all()
    assert torch.load(run.checkpoint, weights_only=False)["episodes"] == 9


def test_resume_refuses_another_configuration(agent_yaml, tmp_path):
    agent, env = load_agent_config(agent_yaml())
    train(agent, env, tmp_path / "run", progress=False)
    other, env2 = load_agent_config(agent_yaml(dqn={"gamma": 0.9}))
    with pytest.raises(RunFolderError, match="another configuration"):
        train(other, env2, tmp_path / "run", resume=True, progress=False)


@pytest.mark.parametrize("dqn", [{}, {"prioritized_replay": True}])  # its sampler draws from numpy
def test_same_seed_gives_the_same_losses(agent_yaml, tmp_path, dqn):
    agent, env = load_agent_config(agent_yaml(training={"episodes": 40, "checkpoint_every_episodes": 100}, dqn=dqn))
    a = pd.read_csv(train(agent, env, tmp_path / "a", progress=False).metrics)
    b = pd.read_csv(train(agent, env, tmp_path / "b", progress=False).metrics)
    updates = torch.load(RunFolder(tmp_path / "a").checkpoint, weights_only=False)["updates"]
    assert updates >= 200
    columns = ["steps", "return", "mean_abs_td_error", "mean_loss", "epsilon"]
    pd.testing.assert_frame_equal(a[columns], b[columns], check_exact=True)
    assert a["mean_loss"].notna().sum() > 20


def test_a_killed_run_leaves_readable_files_and_resumes(agent_yaml, tmp_path):
    path = agent_yaml(training={"episodes": 400, "checkpoint_every_episodes": 5})
    out = tmp_path / "run"
    proc = subprocess.Popen([sys.executable, "-m", "highway_sumo.cli", "train", "--config", str(path),
                             "--out", str(out), "--no-progress"], stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL, start_new_session=True)
    try:
        deadline = time.time() + 120
        while time.time() < deadline:
            if (out / "checkpoint.pt").exists() and len(pd.read_csv(out / "metrics.csv")) >= 12:
                break
            time.sleep(0.2)
        else:
            pytest.fail("training made no progress")
    finally:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
    metrics = pd.read_csv(out / "metrics.csv")  # readable after a SIGKILL
    assert len(metrics) >= 12 and list(metrics["episode"]) == list(range(1, len(metrics) + 1))
    done = torch.load(out / "checkpoint.pt", weights_only=False)["episodes"]
    agent, env = load_agent_config(path, **{"training.episodes": done + 3})
    resumed = pd.read_csv(train(agent, env, out, resume=True, progress=False).metrics)
    assert list(resumed["episode"]) == list(range(1, done + 4))


def test_evaluation_of_a_checkpoint_and_of_the_reference(agent_yaml, tmp_path):
    agent, env = load_agent_config(agent_yaml())
    run = train(agent, env, tmp_path / "run", progress=False)
    summary, out = evaluate(str(run.root), episodes=2, fcd_dir=tmp_path / "fcd")
    assert set(summary["metric"]) >= {"return", "normalised_return", "mean_speed", "distance", "collision",
                                      "lane_changes"}
    assert {"mean", "ci95_low", "ci95_high"} <= set(summary.columns)
    episodes = pd.read_csv(out / "episodes.csv")
    assert list(episodes["seed"]) == [TEST_SEED_BASE, TEST_SEED_BASE + 1]
    actions = pd.read_csv(out / "actions.csv")
    assert len(actions) == episodes["steps"].sum() and actions["action"].between(0, 4).all()
    assert (tmp_path / "fcd" / f"fcd_{TEST_SEED_BASE}.xml").exists()
    # the run's network loaded in two worker processes drives the very same episodes
    _, two = evaluate(str(run.root), episodes=2, out_dir=tmp_path / "two", workers=2)
    for name in ("episodes.csv", "actions.csv"):
        pd.testing.assert_frame_equal(pd.read_csv(out / name), pd.read_csv(two / name), obj=name)

    ref_summary, ref_out = evaluate("reference", episodes=2, out_dir=tmp_path / "ref")
    ref = pd.read_csv(ref_out / "episodes.csv")
    assert list(ref["seed"]) == list(episodes["seed"])  # the very same test seeds
    assert set(ref_summary["metric"]) == set(summary["metric"])


def test_training_seeds_are_refused_for_evaluation(tmp_path):
    with pytest.raises(ConfigError, match="training range"):
        evaluate("reference", seeds=[5], out_dir=tmp_path)


def test_masked_training_and_evaluation_run_end_to_end(agent_yaml, tmp_path):
    # The action mask travels from info through the collector, the replay buffer and the loss.
    agent, env = load_agent_config(agent_yaml(dqn={"mask_actions": True, "double_dqn": True}))
    run = train(agent, env, tmp_path / "run", progress=False)
    assert torch.load(run.checkpoint, weights_only=False)["updates"] > 0
    _, out = evaluate(str(run.root), episodes=2, out_dir=tmp_path / "eval")
    assert len(pd.read_csv(out / "episodes.csv")) == 2


def test_a_trained_policy_drives_in_another_scenario(agent_yaml, tmp_path):
    agent, env = load_agent_config(agent_yaml(env={"overrides": {"simulation": {"episode_s": 5.0},
                                                                 "observation": {"layout": "lanes"}}}))
    run = train(agent, env, tmp_path / "run", progress=False)
    other = tmp_path / "dense.yaml"
    other.write_text("simulation:\n  episode_s: 5.0\ntraffic:\n  vehicles: 40\n  density: 1.5\n")
    _, out = evaluate(str(run.root), episodes=2, env_config=other, out_dir=tmp_path / "dense")
    assert len(pd.read_csv(out / "episodes.csv")) == 2  # the run's lanes observation, the denser scenario
    _, out = evaluate(str(run.root), episodes=1, env_overrides={"traffic.vehicles": 9}, out_dir=tmp_path / "nine")
    assert len(pd.read_csv(out / "episodes.csv")) == 1
    clash = tmp_path / "clash.yaml"
    clash.write_text("observation:\n  vehicles: 8\n")
    with pytest.raises(ConfigError, match="observation differs from the trained policy"):
        evaluate(str(run.root), episodes=1, env_config=clash, out_dir=tmp_path / "x")
    with pytest.raises(ConfigError, match="overrides change observation"):
        evaluate(str(run.root), episodes=1, env_overrides={"observation.layout": "nearest"}, out_dir=tmp_path / "y")


def test_torchrl_csv_logger_writes_the_episode_scalars(agent_yaml, tmp_path):
    agent, env = load_agent_config(agent_yaml())
    run = train(agent, env, tmp_path / "run", progress=False)
    scalars = run.root / "logs" / agent.name / "scalars"
    logged = pd.read_csv(scalars / "distance.csv", header=None, names=["episode", "value"])
    metrics = pd.read_csv(run.metrics)
    assert list(logged["episode"]) == list(metrics["episode"])
    assert logged["value"].to_numpy() == pytest.approx(metrics["distance"].to_numpy(), rel=1e-6)


def test_a_logger_whose_package_is_missing_is_named(agent_yaml, tmp_path):
    import importlib.util

    if importlib.util.find_spec("tensorboard") is not None:
        pytest.skip("tensorboard is installed")
    agent, env = load_agent_config(agent_yaml(training={"loggers": ["csv", "tensorboard"]}))
    with pytest.raises(ConfigError, match="training.loggers: tensorboard needs the tensorboard package"):
        train(agent, env, tmp_path / "run", progress=False)
    assert not (tmp_path / "run" / "config.yaml").exists()  # refused before any file of the run is written
