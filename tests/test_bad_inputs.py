"""Bad inputs and faults of the second reliability round: each one clear error or the correct result.

Families: config files, --set, the command line, FCD files, the Python API, kills and full disks.
Real files and real processes throughout; a full disk is a small tmpfs in a private mount namespace.
"""

from __future__ import annotations

import contextlib
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import gymnasium as gym
import pytest
import torch

from highway_sumo.cli import main
from highway_sumo.config import (
    experiment_with_seeds, load_agent_config, load_config, load_experiment_config,
)
from highway_sumo.errors import ConfigError
from highway_sumo.sim.fcd import FcdError, read_fcd
from highway_sumo.training.run_files import RunFolder, RunFolderError

REPO = Path(__file__).resolve().parents[1]
CLI = [sys.executable, "-m", "highway_sumo.cli"]
SHORT = ["--set", "simulation.episode_s=3", "--set", "traffic.vehicles=4"]


def one_line_error(err: str, *needles: str) -> None:
    assert "Traceback" not in err, err
    lines = [line for line in err.strip().splitlines() if line.startswith("highway-sumo: ")]
    assert len(lines) == 1 and len(err.strip().splitlines()) == 1, err
    for needle in needles:
        assert needle in err, err


def cli_error(capsys, args: list[str], *needles: str) -> None:
    assert main(args) == 2
    one_line_error(capsys.readouterr().err, *needles)


def write_yaml(path: Path, text: str) -> Path:
    path.write_text(text)
    return path


# ------------------------------------------------------------------------------------------------ config
@pytest.mark.parametrize("text, key", [
    ("simulation:\n  episode_s: .inf\n", "simulation.episode_s"),
    ("idm:\n  a: .nan\n", "idm.a"),
    ("idm:\n  delta: true\n", "idm.delta"),
    ("traffic:\n  initial_speed_mps: [true, 20.0]\n", "traffic.initial_speed_mps"),
    ("traffic:\n  spacing_base_m: 0\n  spacing_per_speed_s: 0\n  safe_start: false\n", "overlap"),
    ("traffic:\n  density: 100\n  safe_start: false\n", "overlap"),
    ("road:\n  lanes: 3\nroad:\n  lanes: 2\n", "line 3, column 1: is not valid YAML: the key 'road' is given twice"),
])
def test_env_config_refuses(tmp_path, text, key):
    with pytest.raises(ConfigError, match="bad.yaml") as err:
        load_config(write_yaml(tmp_path / "bad.yaml", text))
    assert key in str(err.value)


def test_a_quoted_number_is_still_a_number(tmp_path):
    assert load_config(write_yaml(tmp_path / "ok.yaml", 'idm:\n  delta: "4"\n')).idm.delta == 4.0


@pytest.mark.parametrize("overrides, message", [
    ({"network.trunk": [-5]}, "network.trunk.0: Input should be greater than 0"),
    ({"network.trunk": [0]}, "network.trunk.0: Input should be greater than 0"),
    ({"network.trunk": [True, True]}, "network.trunk.0: Input should be a valid integer"),
    ({"network.trunk": []}, "network.trunk: give at least one hidden layer"),
    ({"dqn.buffer_size": 10}, "buffer_size (10) must be at least batch_size (64)"),
    ({"dqn.gamma": float("inf")}, "dqn.gamma: Input should be a finite number"),
])
def test_agent_config_refuses(overrides, message):
    with pytest.raises(ConfigError) as err:
        load_agent_config("ddqn", **overrides)
    assert message in str(err.value)


def test_a_bad_network_shape_writes_no_run_folder(agent_yaml, tmp_path, capsys):
    out = tmp_path / "run"
    cli_error(capsys, ["train", "--config", str(agent_yaml(network={"trunk": [-5]})), "--out", str(out)],
              "network.trunk.0")
    assert not out.exists()


def test_experiment_seeds_are_distinct_and_quick_trains_the_seeds_given(tmp_path):
    from highway_sumo.study.study import StudyPlan

    experiment, methods = load_experiment_config("paper")
    with pytest.raises(ConfigError, match="seeds: a training seed is given twice"):
        experiment_with_seeds(experiment, [3, 3])
    with pytest.raises(ConfigError, match="seeds.0"):
        experiment_with_seeds(experiment, [-1])
    chosen = experiment_with_seeds(experiment, [3])
    assert StudyPlan(chosen, methods, tmp_path, quick=True).seeds == (3,)
    assert StudyPlan(chosen, methods, tmp_path, quick=False).seeds == (3,)


def test_a_run_config_cut_short_is_refused(agent_yaml, tmp_path):
    agent, env = load_agent_config(agent_yaml())
    run = RunFolder(tmp_path / "run")
    run.write_config(agent, env)
    assert run.read_config() == (agent, env)
    text = run.config.read_text()
    cut = text[:text.index("vehicles:")] + "vehicles: 3\n"  # as a full disk or an editor might leave it
    run.config.write_text(cut)
    with pytest.raises(RunFolderError, match="cut short or edited"):
        run.read_config()
    # Files of versions before the digest have none, and are read as they are (models/best is one).
    assert RunFolder(REPO / "models" / "best").read_config()[0].name == "ddqn_best"


def test_scenario_parameters_must_be_finite(tmp_path):
    from highway_sumo.env.scenarios import load_scenario

    text = (REPO / "configs" / "scenarios" / "cut_in.yaml").read_text()
    bad = write_yaml(tmp_path / "cut_in.yaml", text.replace("cut_in_gap_m: [5.0, 30.0]", "cut_in_gap_m: [5.0, .inf]"))
    assert bad.read_text() != text
    with pytest.raises(ConfigError, match="finite"):
        load_scenario(bad)


# ------------------------------------------------------------------------------------------------ --set
@pytest.mark.parametrize("setting, message", [
    ("traffic.density=[1,", "is not valid YAML"),
    ("traffic.density=!!python/object:os.system {}", "could not determine a constructor"),
    ("simulation.episode_s=.inf", "simulation.episode_s: Input should be a finite number"),
    ("idm.delta=true", "idm.delta: expected a number"),
])
def test_set_values_are_checked(tmp_path, capsys, setting, message):
    cli_error(capsys, ["evaluate", "--policy", "reference", "--set", setting, "--out", str(tmp_path / "e")],
              message)
    assert not (tmp_path / "e").exists()


# ------------------------------------------------------------------------------------------------ CLI
def test_cli_flag_errors_are_one_line(tmp_path, capsys):
    a_file = write_yaml(tmp_path / "a_file", "x")
    cases = [
        (["episode", "--seed", "-1"], "--seed -1"),
        (["episode", "--json", str(a_file / "x.json")], "is a file, not a folder"),
        (["evaluate", "--policy", "reference", "--fcd", str(a_file), "--out", str(tmp_path / "e")],
         "is a file, not a folder"),
        (["build-net", "--out", str(a_file)], "is a file, not a folder"),
        (["experiment", "paper", "--jobs", "-1", "--out", str(tmp_path / "x")], "parallel_jobs"),
        (["evaluate", "--policy", "reference", "--seeds", "1000000000", "1000000000"], "given twice"),
        (["evaluate", "--policy", "reference", "--episodes", "3", "--seeds", "1000000000"], "disagree"),
        (["evaluate", "--policy", "reference", "--episodes", str(10**12)], "seed range holds"),
        (["evaluate", "--policy", "reference", "--workers", "0"], "--workers 0: at least one process"),
        (["scenarios", "--samples", "0"], "--samples 0: must be between"),
    ]
    for args, message in cases:
        cli_error(capsys, args, message)
    assert not (tmp_path / "x").exists()  # experiment --jobs -1 left no experiment.yaml
    assert not (tmp_path / "e").exists()


def test_an_argument_error_names_the_argument_in_the_api_and_the_flag_on_the_command_line():
    """Below the command line an error names a function's argument as the function does; the command line
    says the flag of the same name (errors.ArgumentError)."""
    from highway_sumo.errors import ArgumentError
    from highway_sumo.evaluation.scenarios import run_scenarios

    with pytest.raises(ArgumentError, match="first_sample=-1: must be from 0") as caught:
        run_scenarios(["reference"], ["cut_in"], samples=1, out_dir=None, first_sample=-1)
    assert caught.value.as_flag().startswith("--first-sample -1: must be from 0")


def test_select_blames_the_flag_it_was_given(agent_yaml, tmp_path, capsys):
    agent, env = load_agent_config(agent_yaml())
    run = RunFolder(tmp_path / "run")
    run.write_config(agent, env)
    cli_error(capsys, ["select", str(run.root), "--episodes", "-1"], "--episodes -1")


def test_replay_picks_the_episode_of_the_fcd_file_or_asks_for_seed(tmp_path, capsys):
    out = tmp_path / "eval"
    assert main(["evaluate", "--policy", "reference", "--episodes", "2", "--fcd", str(out / "fcd"), "--out", str(out),
                 "--no-progress", *SHORT]) == 0
    capsys.readouterr()
    fcd = out / "fcd" / "fcd_1000000001.xml"
    anonymous = shutil.copy(fcd, tmp_path / "episode.xml")
    cli_error(capsys, ["replay", str(anonymous), "--actions", str(out / "actions.csv"), "--no-animation"],
              "holds the actions of 2 episodes", "pass --seed")
    assert main(["replay", str(fcd), "--actions", str(out / "actions.csv"), "--out", str(tmp_path / "r")]) == 0
    assert (tmp_path / "r" / "episode.gif").stat().st_size > 0


# ------------------------------------------------------------------------------------------------ FCD
def test_an_empty_number_in_fcd_is_refused(tmp_path):
    fcd = write_yaml(tmp_path / "fcd.xml", '<fcd-export>\n    <timestep time="0.00">\n'
                     '        <vehicle id="ego" x="" y="2.0" angle="90.0" type="ego" speed="20.0" pos="55.0" '
                     'lane="e_1" slope="0.0"/>\n    </timestep>\n</fcd-export>\n')
    with pytest.raises(FcdError, match="line 3: an attribute of .* is empty or not a number"):
        read_fcd(fcd)


def test_a_killed_episode_leaves_no_cut_fcd_file(tmp_path):
    """SUMO writes each FCD file under a hidden partial name; it gets its own name only when whole."""
    pattern = tmp_path / "fcd_{episode}.xml"
    proc = subprocess.Popen([*CLI, "episode", "--episodes", "20", "--fcd", str(pattern)],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.time() + 90
    while not (tmp_path / "fcd_2.xml").exists() and time.time() < deadline:
        time.sleep(0.05)
    proc.kill()
    proc.wait()
    named = sorted(tmp_path.glob("fcd_*.xml"))
    assert named, "no episode finished in 90 s"
    for path in named:
        assert read_fcd(path, require="ego").time.max() > 0  # whole, or it would not be there
    assert list(tmp_path.glob(".fcd_*.partial.xml"))  # the killed episode's file, hidden


# ------------------------------------------------------------------------------------------------ API
def test_calls_before_reset_and_bad_reset_arguments(make_env):
    env = make_env(render_mode="rgb_array", **{"simulation.episode_s": 3.0, "traffic.vehicles": 4})
    for call in (env.action_mask, env.render):
        with pytest.raises(gym.error.ResetNeeded, match="before calling env.reset"):
            call()
    for options in ({"foo": 1}, "abc"):
        with pytest.raises(ConfigError, match="option"):
            env.reset(seed=0, options=options)
    with pytest.raises(ConfigError, match="seed"):
        env.reset(seed=-1)
    env.reset(seed=0, options={})
    assert env.action_mask().shape == (5,) and env.render().ndim == 3


def test_a_network_of_another_observation_shape_is_named(agent_yaml, tmp_path):
    from highway_sumo.agents.dqn import build_actor
    from highway_sumo.agents.torchrl_env import env_spaces
    from highway_sumo.training.greedy import greedy_policy

    agent, env = load_agent_config(agent_yaml())
    run = RunFolder(tmp_path / "run")
    run.write_config(agent, env)
    shape, spec = env_spaces(env)
    other = (shape[0] + 2, *shape[1:])
    torch.save({"actor": build_actor(agent, other, spec).state_dict(), "episodes": 1,
                "observation_shape": list(other)}, run.model)
    with pytest.raises(RunFolderError, match=rf"shape \({other[0]}, .*but .* of shape \({shape[0]}, "):
        greedy_policy(run)


# ------------------------------------------------------------------------------------------------ kills
def test_sigterm_stops_training_cleanly(agent_yaml, tmp_path):
    out = tmp_path / "run"
    proc = subprocess.Popen([*CLI, "train", "--config", str(agent_yaml(training={"episodes": 400})), "--out", str(out),
                             "--no-progress"], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    deadline = time.time() + 90
    while not (out / "checkpoint.pt").exists() and time.time() < deadline:
        time.sleep(0.1)
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 143
    one_line_error(err, "terminated", "--resume")
    assert "leaked" not in err
    assert (out / ".lock").read_text() == ""  # released and cleared
    assert RunFolder(out).state == "checkpointed"


def test_ctrl_c_to_the_process_group_stops_async_training_cleanly(agent_yaml, tmp_path):
    """A terminal's Ctrl-C reaches the collector's process too: it leaves the signal to the trainer,
    which stops between batches (before, the trainer could wait forever for the dead collector)."""
    out = tmp_path / "run"
    config = agent_yaml(training={"episodes": 400, "collection": "async"})
    proc = subprocess.Popen([*CLI, "train", "--config", str(config), "--out", str(out), "--no-progress"],
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, start_new_session=True)
    try:
        deadline = time.time() + 90
        while not (out / "checkpoint.pt").exists() and time.time() < deadline:
            time.sleep(0.1)
        os.killpg(proc.pid, signal.SIGINT)
        _, err = proc.communicate(timeout=60)
    finally:
        with contextlib.suppress(ProcessLookupError):
            os.killpg(proc.pid, signal.SIGKILL)
    assert proc.returncode == 130
    one_line_error(err, "interrupted at episode", "--resume continues from the last checkpoint, episode")
    assert RunFolder(out).state == "checkpointed"


def _group_members(pgid: int) -> list[int]:
    """The live processes of process group ``pgid`` (field 5 of /proc/PID/stat, after the command's name)."""
    members = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        with contextlib.suppress(OSError):
            fields = stat.read_text().rsplit(")", 1)[1].split()
            if int(fields[2]) == pgid and fields[0] != "Z":
                members.append(int(stat.parent.name))
    return members


def test_ctrl_c_while_candidates_are_scored_beside_training_stops_both(agent_yaml, tmp_path):
    """training.validation.while_training: the scoring process leaves a Ctrl-C to the trainer, which ends it."""
    out = tmp_path / "run"
    config = agent_yaml(training={"episodes": 400, "validation": {"episodes": 50, "every_episodes": 2,
                                                                  "while_training": True}})
    proc = subprocess.Popen([*CLI, "train", "--config", str(config), "--out", str(out), "--no-progress"],
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, start_new_session=True)
    try:
        deadline = time.time() + 90
        while not ((out / "checkpoint.pt").exists() and len(_group_members(proc.pid)) > 1) and time.time() < deadline:
            time.sleep(0.1)
        assert len(_group_members(proc.pid)) > 1, "no scoring process beside training"
        os.killpg(proc.pid, signal.SIGINT)
        _, err = proc.communicate(timeout=60)
        time.sleep(0.5)
        left = _group_members(proc.pid)
    finally:
        with contextlib.suppress(ProcessLookupError):
            os.killpg(proc.pid, signal.SIGKILL)
    assert proc.returncode == 130
    one_line_error(err, "interrupted", "--resume")
    assert left == []
    assert RunFolder(out).state == "checkpointed"


def test_the_lock_text_of_a_killed_run_says_it_may_be_stale(agent_yaml, tmp_path):
    out = tmp_path / "run"
    proc = subprocess.Popen([*CLI, "train", "--config", str(agent_yaml(training={"episodes": 400})), "--out", str(out),
                             "--no-progress"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.time() + 90
    while not (out / "metrics.csv").exists() and time.time() < deadline:
        time.sleep(0.1)
    proc.kill()
    proc.wait()
    assert "stale" in (out / ".lock").read_text()
    with RunFolder(out).lock():  # the lock died with its process
        pass


# ------------------------------------------------------------------------------------------------ full disk
def _private_tmpfs_works() -> bool:
    if shutil.which("unshare") is None:
        return False
    probe = subprocess.run(["unshare", "-rm", "sh", "-c", "mount -t tmpfs -o size=64k tmpfs /mnt"],
                           capture_output=True)
    return probe.returncode == 0


full_disk = pytest.mark.skipif(not _private_tmpfs_works(), reason="no private mount namespace (unshare -rm) here")


def on_small_disk(disk: Path, kib: int, command: list[str], free_kib: int | None = None) -> subprocess.CompletedProcess:
    """``command`` with ``disk`` a tmpfs of ``kib`` KiB of which ``free_kib`` are left free (a filler takes the rest)."""
    disk.mkdir(exist_ok=True)
    fill = "" if free_kib is None else \
        f"dd if=/dev/zero of={disk}/.filler bs=1024 count={kib - free_kib} 2>/dev/null; "
    script = f"mount -t tmpfs -o size={kib}k tmpfs {disk} && {fill}exec \"$@\"; "
    return subprocess.run(["unshare", "-rm", "sh", "-c", script, "sh", *command], capture_output=True, text=True,
                          timeout=300)


def _leftovers(folder: Path) -> list[str]:
    return [p.name for p in folder.rglob("*") if p.name.endswith(".tmp") or (p.is_file() and p.stat().st_size == 0
                                                                           and p.name != ".lock")]


@full_disk
def test_training_on_a_full_disk_is_one_line(agent_yaml, tmp_path):
    disk = tmp_path / "disk"
    proc = on_small_disk(disk, 256, [*CLI, "train", "--config", str(agent_yaml(training={"episodes": 400})),
                                     "--out", str(disk / "run"), "--no-progress"])
    assert proc.returncode == 2, proc.stderr
    one_line_error(proc.stderr, "No space left on device")


@full_disk
def test_evaluate_on_a_full_disk_leaves_none_of_its_tables(tmp_path):
    disk = tmp_path / "disk"  # the mount ends with its namespace: look inside it, in the same shell
    proc = on_small_disk(disk, 256, ["sh", "-c", f"{' '.join(CLI)} evaluate --policy reference --episodes 2 --out "
                                     f"{disk}/eval --no-progress {' '.join(SHORT)}; echo rc=$?; ls -a {disk}/eval"],
                         free_kib=8)
    assert "rc=2" in proc.stdout, proc.stdout + proc.stderr
    one_line_error(proc.stderr, "No space left on device")
    assert proc.stdout.split()[-3:] == [".", "..", ".lock"], proc.stdout


@full_disk
def test_fcd_and_replay_on_a_full_disk(tmp_path):
    disk = tmp_path / "disk"
    proc = on_small_disk(disk, 256, ["sh", "-c", f"{' '.join(CLI)} episode --episodes 2 --fcd {disk}/fcd_{{episode}}.xml; "
                                     f"echo rc=$?; ls -a {disk}"], free_kib=16)
    assert "rc=2" in proc.stdout, proc.stdout + proc.stderr
    one_line_error(proc.stderr, "could not be written whole")
    assert not [name for name in proc.stdout.split() if "fcd_" in name], proc.stdout  # none cut, none partial

    fcd = tmp_path / "fcd.xml"
    assert main(["episode", "--fcd", str(fcd), "--config", str(REPO / "configs" / "env" / "paper.yaml")]) == 0
    proc = on_small_disk(disk, 256, ["sh", "-c", f"{' '.join(CLI)} replay {fcd} --out {disk}/r --no-animation; "
                                     f"echo rc=$?; ls -a {disk}/r"], free_kib=4)
    assert "rc=2" in proc.stdout, proc.stdout + proc.stderr
    one_line_error(proc.stderr, "No space left on device")
    assert "space_time.png" not in proc.stdout.split()


@full_disk
def test_episode_json_on_a_full_disk_is_one_line(tmp_path):
    disk = tmp_path / "disk"
    proc = on_small_disk(disk, 64, [*CLI, "episode", "--json", str(disk / "x.json"), "--config",
                                    str(REPO / "configs" / "env" / "paper.yaml")], free_kib=0)
    assert proc.returncode == 2, proc.stderr
    one_line_error(proc.stderr, "No space left on device")
