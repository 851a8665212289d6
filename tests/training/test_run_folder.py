"""A run folder as a state machine with one lock: created, checkpointed, finished; overwrite,
stale temporary files, a corrupt config, full disks and read-only outputs."""

import errno
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest

from highway_sumo.config import load_agent_config
from highway_sumo.errors import ConfigError, HighwaySumoError
from highway_sumo.evaluation.evaluate import evaluate
from highway_sumo.training.run_files import MetricsFile, RunFolder, RunFolderError
from highway_sumo.training.train import train


def _train_in_background(config: Path, out: Path) -> subprocess.Popen:
    """``highway-sumo train`` of ``config`` into ``out`` in a process of its own, its output dropped."""
    return subprocess.Popen([sys.executable, "-m", "highway_sumo.cli", "train", "--config", str(config), "--out",
                             str(out), "--no-progress"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


def _wait_until(ready, seconds: float) -> None:
    deadline = time.time() + seconds
    while not ready() and time.time() < deadline:
        time.sleep(0.1)


def test_a_start_that_never_checkpointed_is_redone_and_cannot_be_resumed(agent_yaml, tmp_path):
    agent, env = load_agent_config(agent_yaml())
    run = RunFolder(tmp_path / "run")
    run.root.mkdir()
    run.config.write_text("agent: {}\n")  # what a start killed before its first checkpoint leaves
    run.metrics.write_text(",".join(["episode", "return"]) + "\n")
    assert run.state == "created"
    with pytest.raises(RunFolderError, match="nothing to resume .* start it again without --resume"):
        train(agent, env, run.root, resume=True, progress=False)
    train(agent, env, run.root, progress=False)
    assert run.state == "finished" and len(pd.read_csv(run.metrics)) == 6


def test_overwrite_starts_a_finished_run_again(agent_yaml, tmp_path):
    agent, env = load_agent_config(agent_yaml())
    run = train(agent, env, tmp_path / "run", progress=False)
    first = pd.read_csv(run.metrics)
    train(agent, env, run.root, progress=False, overwrite=True)
    pd.testing.assert_frame_equal(pd.read_csv(run.metrics).drop(columns="wall_time_s"),
                                  first.drop(columns="wall_time_s"))


def test_stale_temporary_files_are_removed_at_start(agent_yaml, tmp_path):
    agent, env = load_agent_config(agent_yaml())
    run = train(agent, env, tmp_path / "run", progress=False)
    stale = run.root / ".checkpoint.pt.abc123.tmp"  # a kill between write and rename leaves this
    stale.write_bytes(b"x" * 1000)
    longer, _ = load_agent_config(agent_yaml(), **{"training.episodes": 7})
    train(longer, env, run.root, resume=True, progress=False)
    assert not stale.exists()


def test_a_second_evaluate_into_the_same_folder_is_refused(tmp_path):
    out = tmp_path / "eval"
    command = [sys.executable, "-m", "highway_sumo.cli", "evaluate", "--policy", "reference", "--out", str(out),
               "--no-progress"]
    first = subprocess.Popen(command + ["--episodes", "40"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        _wait_until(lambda: (out / ".lock").exists() and (out / ".lock").read_text(), 60)
        second = subprocess.run(command + ["--episodes", "1"], capture_output=True, text=True)
        assert second.returncode == 2
        assert f"is in use: process {first.pid} has been evaluating into it" in second.stderr
        assert not (out / "episodes.csv").exists()  # the second wrote nothing
    finally:
        first.kill()
        first.wait()


def test_a_second_process_training_into_the_same_folder_is_refused(agent_yaml, tmp_path):
    path = agent_yaml(training={"episodes": 400})
    out = tmp_path / "run"
    first = _train_in_background(path, out)
    try:
        _wait_until(lambda: (out / "metrics.csv").exists(), 60)
        for extra in ([], ["--resume"]):
            second = subprocess.run([sys.executable, "-m", "highway_sumo.cli", "train", "--config", str(path),
                                     "--out", str(out), "--no-progress", *extra], capture_output=True, text=True)
            assert second.returncode == 2
            assert f"is in use: process {first.pid} has been training into it" in second.stderr
            assert "Traceback" not in second.stderr
    finally:
        first.kill()
        first.wait()


def test_corrupt_run_config_is_named(tmp_path):
    run = RunFolder(tmp_path / "run")
    run.root.mkdir()
    run.config.write_text("agent: [unclosed\n")
    with pytest.raises(RunFolderError, match="config.yaml is not a run configuration this version can read"):
        run.read_config()
    run.config.write_text("agent: {dqn: {gamma: 7}}\nenv: {}\n")
    with pytest.raises(RunFolderError, match="config.yaml is not a run configuration"):
        run.read_config()


def test_a_full_disk_leaves_whole_rows(tmp_path, monkeypatch):
    metrics = MetricsFile(tmp_path / "metrics.csv", ["episode", "return"])
    metrics.append({"episode": 1, "return": 2.5})
    real_write = os.write

    def short_write(fd, data):  # the disk fills half way through the row
        real_write(fd, data[: len(data) // 2])
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(os, "write", short_write)
    with pytest.raises(RunFolderError, match="No space left on device.*keeps its last whole row"):
        metrics.append({"episode": 2, "return": 3.5})
    monkeypatch.setattr(os, "write", real_write)
    assert (tmp_path / "metrics.csv").read_text() == "episode,return\n1,2.5\n"


def test_a_metrics_file_of_another_version_keeps_its_columns(tmp_path):
    # a run begun before a metric was added, resumed after: its rows stay under its own header, readable
    path = tmp_path / "metrics.csv"
    path.write_text("episode,return\n1,2.5\n")
    MetricsFile(path, ["episode", "return", "stranded"]).append({"episode": 2, "return": 3.5, "stranded": True})
    assert path.read_text() == "episode,return\n1,2.5\n2,3.5\n"


def test_unwritable_output_fails_before_any_episode(agent_yaml, tmp_path):
    blocker = tmp_path / "a_file"  # a folder cannot be made under a file (as under a read-only mount)
    blocker.write_text("")
    agent, env = load_agent_config(agent_yaml())
    with pytest.raises(HighwaySumoError, match="cannot write to .*a_file/run"):
        train(agent, env, blocker / "run", progress=False)
    started = time.perf_counter()
    with pytest.raises(HighwaySumoError, match="cannot write to .*a_file/eval"):
        evaluate("reference", episodes=50, out_dir=blocker / "eval")
    assert time.perf_counter() - started < 5  # refused before the 50 episodes, not after


def test_epsilon_that_rises_is_a_config_error(agent_yaml):
    with pytest.raises(ConfigError, match="epsilon_end .* must not exceed epsilon_start"):
        load_agent_config(agent_yaml(dqn={"epsilon_start": 0.1, "epsilon_end": 0.5}))


def test_a_model_of_another_network_is_named(agent_yaml, tmp_path):
    import torch

    agent, env = load_agent_config(agent_yaml())
    run = train(agent, env, tmp_path / "run", progress=False)
    other, _ = load_agent_config(agent_yaml(network={"trunk": [8]}))
    other_run = train(other, env, tmp_path / "other", progress=False)
    run.model.write_bytes(other_run.model.read_bytes())
    with pytest.raises(RunFolderError, match="model.pt does not hold the network .*config.yaml describes"):
        evaluate(str(run.root), episodes=1, out_dir=tmp_path / "eval")
    torch.save({"something": "else"}, run.model)
    with pytest.raises(RunFolderError, match="does not hold the network"):
        evaluate(str(run.root), episodes=1, out_dir=tmp_path / "eval")


def test_resume_of_a_finished_run_says_so(agent_yaml, tmp_path):
    agent, env = load_agent_config(agent_yaml())
    run = train(agent, env, tmp_path / "run", progress=False)
    with pytest.raises(RunFolderError, match="already finished its 6 episodes: pass a larger --episodes"):
        train(agent, env, run.root, resume=True, progress=False)


def test_select_is_refused_while_train_writes_the_run(agent_yaml, tmp_path):
    path = agent_yaml(training={"episodes": 400, "validation": {"episodes": 2, "every_episodes": 4}})
    out = tmp_path / "run"
    first = _train_in_background(path, out)
    try:
        _wait_until(lambda: (out / "candidates").is_dir(), 90)
        second = subprocess.run([sys.executable, "-m", "highway_sumo.cli", "select", str(out), "--episodes", "2",
                                 "--no-progress"], capture_output=True, text=True)
        assert second.returncode == 2
        assert f"is in use: process {first.pid} has been training into it" in second.stderr
        assert not (out / "validation.csv").exists()  # select wrote nothing (model.pt is the trainer's checkpoint)
    finally:
        first.kill()
        first.wait()


def _children(pid: int) -> set[int]:
    """The processes whose parent is ``pid`` (Linux /proc)."""
    found = set()
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[1]) == pid:
            found.add(int(stat.parent.name))
    return found


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"


@pytest.mark.skipif(not Path("/proc").is_dir(), reason="reads the process table from /proc")
def test_the_scoring_process_ends_with_a_trainer_killed_by_sigkill(agent_yaml, tmp_path):
    """train with scoring while training, SIGKILLed once the scorer runs (as the OOM killer would): the
    scorer must not live on, re-parented to init, blocked on its queue."""
    path = agent_yaml(training={"episodes": 400, "validation": {"episodes": 2, "every_episodes": 2,
                                                                 "while_training": True}})
    out = tmp_path / "run"
    trainer = _train_in_background(path, out)
    try:
        deadline, children = time.time() + 120, set()
        while time.time() < deadline and not (children and any((out / "candidates").glob("*.pt"))):
            children = _children(trainer.pid)
            time.sleep(0.2)
        assert children, "the scoring process never started"
        time.sleep(1.0)  # the scorer is past its imports
    finally:
        trainer.send_signal(signal.SIGKILL)
        trainer.wait()
    # the scorer at once; multiprocessing's resource tracker once the scorer's end closed its pipe
    deadline = time.time() + 60
    while time.time() < deadline and any(_alive(pid) for pid in children):
        time.sleep(0.2)
    assert not any(_alive(pid) for pid in children)


def test_evaluating_another_network_keeps_its_own_tables_and_names_it(tmp_path, capsys):
    import json
    import shutil

    from highway_sumo.cli import main

    run = tmp_path / "run"
    shutil.copytree(Path(__file__).resolve().parents[2] / "models" / "best", run)
    shutil.copy(run / "model.pt", run / "model_last.pt")
    assert main(["evaluate", "--policy", str(run), "--episodes", "1", "--no-progress"]) == 0
    assert main(["evaluate", "--policy", str(run), "--model", "model_last.pt", "--episodes", "1", "--no-progress"]) == 0
    assert json.loads((run / "evaluation" / "evaluation.json").read_text())["network"] == str(run / "model.pt")
    other = json.loads((run / "evaluation_model_last" / "evaluation.json").read_text())
    assert other["network"] == str(run / "model_last.pt")
    assert "has not finished" not in capsys.readouterr().err
    (run / "train_summary.json").unlink()  # what a kill before the end, or an interrupted selection, leaves
    assert main(["evaluate", "--policy", str(run), "--episodes", "1", "--no-progress"]) == 0
    assert "has not finished (no train_summary.json)" in capsys.readouterr().err
