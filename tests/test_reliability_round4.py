"""The fourth reliability round (issue 46): stale caches, resumes that accept a changed run, interrupts that
don't stop, FCDs lost under TraCI, and the papercuts. Each case ends in one clear error naming the problem,
or in the right result, with nothing half-written. Real SUMO, real files, real processes."""

from __future__ import annotations

import json
import logging
import os
import re
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import highway_sumo
from highway_sumo.cli import main
from highway_sumo.config import load_agent_config
from highway_sumo.env.scenarios import load_scenarios
from highway_sumo.errors import ArgumentError, ConfigError
from highway_sumo.evaluation.evaluate import evaluate
from highway_sumo.evaluation.scorecard import _baselines_key, _cached_baselines, random_traffic_row, scorecard
from highway_sumo.rollout.pool import capped_workers, cores
from highway_sumo.sim.fcd import FcdError
from highway_sumo.training.run_files import RunFolderError
from highway_sumo.training.train import train

REPO = Path(__file__).resolve().parents[1]
SHORT = {"simulation.episode_s": 3.0}
RING = {"config": "ring", "overrides": {"traffic": {"warmup_s": 10.0}, "simulation": {"episode_s": 4.0}}}


# ------------------------------------------------------------------ 1. the scorecard's cache
def test_the_scorecards_cache_key_holds_the_family_contents_the_seeds_and_the_code(tmp_path):
    mine = tmp_path / "my.yaml"
    shutil.copy(REPO / "configs" / "scenarios" / "stopped_vehicle.yaml", mine)
    key = _baselines_key(2, 1, load_scenarios([str(mine)]))
    (tmp_path / "bl").mkdir()
    (tmp_path / "bl" / "baselines.json").write_text(json.dumps(key))
    assert _cached_baselines(tmp_path / "bl", key)
    mine.write_text(re.sub(r"distance_m: \[[^]]*\]", "distance_m: [5.0, 6.0]", mine.read_text()))
    changed = _baselines_key(2, 1, load_scenarios([str(mine)]))
    assert changed["families"] != key["families"] and not _cached_baselines(tmp_path / "bl", changed)
    assert _baselines_key(3, 1, load_scenarios([str(mine)]))["seeds"] != changed["seeds"]
    assert key["code"].startswith(highway_sumo.__version__ + "+")


# ------------------------------------------------------------------ 2. a resume of another run
def test_a_resume_with_another_agent_count_is_refused_by_name(agent_yaml, tmp_path):
    shared = {"controlled_vehicles": 3, "episodes": 3, "checkpoint_every_episodes": 3}
    agent, env = load_agent_config(agent_yaml(env=RING, training=shared))
    run = train(agent, env, tmp_path / "run", progress=False)
    two, env_two = load_agent_config(agent_yaml(env=RING, training={**shared, "controlled_vehicles": 2,
                                                                     "episodes": 6}))
    with pytest.raises(RunFolderError, match="training.controlled_vehicles differ"):
        train(two, env_two, run.root, resume=True, progress=False)
    assert len(pd.read_csv(run.metrics)) == 3  # untouched
    longer, _ = load_agent_config(agent_yaml(env=RING, training={**shared, "episodes": 6,
                                                                  "checkpoint_every_episodes": 2}))
    assert run.changed_keys(longer, env) == []  # how long and how often to checkpoint may change


# ------------------------------------------------------------------ 3. Ctrl-C ends the workers
@pytest.mark.skipif(not hasattr(os, "killpg"), reason="process groups are POSIX")
def test_ctrl_c_stops_evaluate_with_workers_at_once(tmp_path):
    fcd = tmp_path / "fcd"
    proc = subprocess.Popen([sys.executable, "-m", "highway_sumo.cli", "evaluate", "--policy", "reference",
                             "--episodes", "40", "--workers", "2", "--fcd", str(fcd), "--out", str(tmp_path / "out"),
                             "--no-progress"], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                            start_new_session=True)
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and len(list(fcd.glob("fcd_*.xml"))) < 2:  # both sides are driving
        time.sleep(0.2)
    os.killpg(proc.pid, signal.SIGINT)  # as a terminal's Ctrl-C: the whole group
    start = time.monotonic()
    _, err = proc.communicate(timeout=30)
    assert proc.returncode == 130 and "interrupted" in err and "Traceback" not in err
    assert time.monotonic() - start < 5
    time.sleep(2)  # a worker still playing would write or name another file by now
    files = sorted(p.name for p in fcd.iterdir())
    time.sleep(2)
    assert sorted(p.name for p in fcd.iterdir()) == files and not [f for f in files if "partial" in f]
    with pytest.raises(ProcessLookupError):
        os.killpg(proc.pid, 0)  # nobody of the group is left


# ------------------------------------------------------------------ 4. per-episode FCD under TraCI
def test_every_episodes_fcd_is_whole_under_traci(tmp_path):
    env = highway_sumo.parallel_env(3, sumo={"backend": "traci"}, fcd_output=str(tmp_path / "f_{seed}.xml"),
                                    **{"traffic.warmup_s": 5.0, "simulation.episode_s": 3.0})
    try:
        for seed in (7, 8):
            env.reset(seed=seed)
            while env.agents:
                env.step({a: 1 for a in env.agents})
        env.reset(seed=9)
    finally:
        env.close()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["f_7.xml", "f_8.xml", "f_9.xml"]


# ------------------------------------------------------------------ 5, 6, 12: what evaluate refuses at once
@pytest.mark.parametrize("policy, config, overrides, message", [
    ("reference", "merge", {"traffic.controlled_share": 0.5},
     "traffic.controlled_share 0.5: --policy reference drives the ego through the simulation"),
    ("competent", "ring", {}, "--policy competent does not fit the road 'ring'"),
    ("lookahead", "ring", {}, "--policy lookahead does not fit the road 'ring'"),
    ("brake", "ring", {}, "--policy brake does not fit the road 'ring'"),
    ("tuned_reference", "ring", {}, "--policy tuned_reference does not fit the road 'ring'"),
])
def test_what_evaluate_cannot_drive_is_refused_by_name(tmp_path, policy, config, overrides, message):
    with pytest.raises(ConfigError, match=message):
        evaluate(policy, episodes=1, env_config=config, env_overrides=overrides, out_dir=tmp_path)
    assert not (tmp_path / "episodes.csv").exists()


def test_a_misspelled_policy_names_the_nearest_fixed_policy(tmp_path):
    with pytest.raises(ArgumentError, match="did you mean follower_stopper.*the fixed policies: reference"):
        evaluate("follower_stoper", episodes=1, out_dir=tmp_path)


# ------------------------------------------------------------------ 7. a scorecard checks before it drives
def test_a_misspelled_family_is_refused_before_any_episode_and_the_old_scorecard_stays(tmp_path):
    out = tmp_path / "card"
    out.mkdir()
    (out / "scorecard.md").write_text("the old page\n")
    start = time.monotonic()
    with pytest.raises(ConfigError, match="'cut_inn' is neither a scenario file nor a shipped scenario"):
        scorecard("idle", episodes=2, samples=1, families=["cut_inn"], out_dir=out, baselines_dir=tmp_path / "bl")
    assert time.monotonic() - start < 10
    assert (out / "scorecard.md").read_text() == "the old page\n" and not (out / "random").exists()


def test_the_scorecards_progress_interval_stays_above_zero():
    episodes = pd.DataFrame({"distance": [5.0, 2000.0], "collision": [True, False], "lane_changes": [0, 0]})
    row = random_traffic_row("x", episodes, pd.DataFrame({"time_headway_s": [1.0]}))
    assert row["progress_low"] == 0.0


# ------------------------------------------------------------------ 8, 13: parallel_env and ControlledShare
def test_a_refused_parallel_step_changes_nothing_and_the_small_ones():
    env = highway_sumo.parallel_env(np.int64(3), **{"traffic.warmup_s": 5.0, "simulation.episode_s": 3.0})
    try:
        with pytest.raises(RuntimeError, match="call reset"):
            env.state()
        env.reset(seed=0)
        targets = dict(env._env.sim.controlled.targets)
        with pytest.raises(ValueError, match="action 9 is not one of the integers"):
            env.step({"ego": 9, "car6": 3, "car14": 3})
        assert env._env.sim.controlled.targets == targets
        with pytest.raises(NotImplementedError, match="draws nothing; write the episode's FCD"):
            env.render()
    finally:
        env.close()
    with pytest.raises(RuntimeError, match="closed"):
        env.state()
    with pytest.raises(ConfigError, match="render_mode='human': parallel_env draws nothing"):
        highway_sumo.parallel_env(2, render_mode="human")
    with pytest.raises(ConfigError, match="traffic.controlled_vehicles is parallel_env's to set"):
        highway_sumo.parallel_env(2, traffic={"controlled_vehicles": 4})


def test_controlled_share_refuses_an_unknown_car_and_a_fraction(make_env):
    from highway_sumo.env.controlled_share import ControlledShare

    env = make_env("merge", **{"simulation.episode_s": 4.0, "traffic.controlled_share": 0.25})
    share = ControlledShare(env)
    env.reset(seed=1)
    share.reset()
    for _ in range(3):
        seen = share.observe()
        env.step(1)
    assert seen, "no controlled car on the road after 3 s"
    car = next(iter(seen))
    with pytest.raises(ValueError, match="nobody is not a controlled car on the road"):
        share.apply({car: 3, "nobody": 3})
    with pytest.raises(ValueError, match="action 1.7 is not one of the integers"):
        share.apply({car: 1.7})


# ------------------------------------------------------------------ 9. the results scripts check first
@pytest.mark.parametrize("script, args, message", [
    ("merge_share.py", ["--shares", "0.1", "0.1", "--seeds", "1"], "--shares: 0.1 named twice"),
    ("merge_share.py", ["--seeds", "1", "--learned", "out/nope"], "out/nope is not a run folder"),
    ("ring_waves.py", ["--follower-stopper", "4", "4", "--seeds", "1"], "--follower-stopper: 4 named twice"),
    ("ring_waves.py", ["--shared", "-1"], "--shared -1: from 0"),
    ("ring_waves.py", ["--config", "paper"], "--config paper: its road is 'straight'"),
])
def test_a_results_scripts_bad_input_is_one_line_before_any_episode(tmp_path, script, args, message):
    start = time.monotonic()
    proc = subprocess.run([sys.executable, str(REPO / "scripts" / "results" / script), *args, "--out",
                           str(tmp_path / "out")], capture_output=True, text=True, timeout=120)
    assert proc.returncode != 0 and message in proc.stderr and "Traceback" not in proc.stderr
    assert time.monotonic() - start < 20 and not (tmp_path / "out" / "table.md").exists()


# ------------------------------------------------------------------ 10, 14: workers
def test_workers_are_capped_at_the_cores_and_the_work_and_say_so(caplog):
    with caplog.at_level(logging.WARNING, logger="highway_sumo"):
        assert capped_workers(64, 8) == min(cores(), 8)
        assert capped_workers(3, 1) == 1
    if cores() < 8:
        assert f"this machine has {cores()} cores" in caplog.text


# ------------------------------------------------------------------ 11. a killed run's FCDs
def test_an_evaluation_clears_a_killed_runs_partial_and_stale_fcds(tmp_path, capsys):
    fcd = tmp_path / "fcd"
    fcd.mkdir()
    (fcd / ".fcd_1000000007.partial.xml").write_text("<fcd-export>")  # what a SIGKILL leaves
    (fcd / "fcd_1000000007.xml").write_text("<fcd-export></fcd-export>\n")  # an earlier run's episode
    evaluate("idle", episodes=1, fcd_dir=fcd, out_dir=tmp_path / "out", env_overrides=SHORT)
    assert sorted(p.name for p in fcd.iterdir()) == ["fcd_1000000000.xml"]


# ------------------------------------------------------------------ 13. replay
def _record_a_short_ring(fcd: Path) -> None:
    """A ring episode's FCD: 4 s of warm-up, 2 s of the ego's driver (IDLE)."""
    env = highway_sumo.parallel_env(1, fcd_output=str(fcd), **{"traffic.warmup_s": 4.0, "simulation.episode_s": 2.0})
    try:
        env.reset(seed=1)
        while env.agents:
            env.step({a: 1 for a in env.agents})
    finally:
        env.close()


def test_replay_refuses_a_from_s_that_is_no_time_before_the_end(tmp_path):
    from highway_sumo.analysis.replay import replay

    fcd = tmp_path / "fcd_1.xml"
    _record_a_short_ring(fcd)
    for bad, message in ((float("nan"), "--from-s nan: give a time"), (float("inf"), "--from-s inf: give a time"),
                         (50.0, "--from-s 50: at or past the end")):
        with pytest.raises(FcdError, match=message):
            replay(fcd, tmp_path / "r", animate=False, from_s=bad)
    assert not (tmp_path / "r").exists()
    metrics, _ = replay(fcd, tmp_path / "r", animate=False)  # shorter than the shipped warm-up: from 0
    assert metrics["ring"]["flow_veh_per_h"] > 0


# ------------------------------------------------------------------ 15. the command line's papercuts
@pytest.mark.parametrize("argv, hint", [
    (["evaluate", "--policy", "reference", "--epsiodes", "5"], "--epsiodes: did you mean --episodes?"),
    (["experiment", "paper", "--quik"], "--quik: did you mean --quick?"),
])
def test_a_misspelled_flag_names_the_subcommands_nearest_flag(capsys, argv, hint):
    with pytest.raises(SystemExit) as stop:
        main(argv)
    err = capsys.readouterr().err
    assert stop.value.code == 2 and hint in err and f"usage: highway-sumo {argv[0]}" in err


def test_train_on_an_env_config_names_the_agent_that_trains_there(capsys):
    assert main(["train", "--config", "ring", "--episodes", "1"]) == 2
    assert "ring is an env config (a road and its traffic), not an agent: train there with --config ddqn_ring" \
        in capsys.readouterr().err


def test_a_refused_train_does_not_first_say_it_is_training(tmp_path, capsys):
    shutil.copytree(REPO / "models" / "best", tmp_path / "best", ignore=shutil.ignore_patterns("evaluation*"))
    assert main(["train", "--config", "ddqn_best", "--out", str(tmp_path / "best"), "--episodes", "1"]) == 2
    out, err = capsys.readouterr()
    assert "training" not in out and "already holds a finished run" in err


def test_the_help_names_every_fixed_policy_and_the_scorecards_cost(capsys):
    for argv, needed in ((["evaluate", "--help"], "follower_stopper"), (["scorecard", "--help"], "tens of minutes")):
        with pytest.raises(SystemExit):
            main(argv)
        assert needed in " ".join(capsys.readouterr().out.split())


def test_a_fixed_policys_worker_imports_no_torch():
    # what a rollout worker imports to drive a fixed policy's chunk (rollout/runner.py, evaluation/policy.py)
    probe = ("import sys\nfrom highway_sumo.rollout import runner\n"
             "from highway_sumo.evaluation.policy import PolicySpec, policy_act\n"
             "policy_act(PolicySpec.parse('reference'))\nprint('torch' in sys.modules)")
    proc = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0 and proc.stdout.strip() == "False", proc.stderr[-2000:]


def test_a_ring_run_is_pointed_to_evaluate_and_its_evaluation_to_replay(agent_yaml, tmp_path, capsys):
    config = agent_yaml(env=RING, training={"episodes": 1, "checkpoint_every_episodes": 1},
                        dqn={"warmup_frames": 1000})
    run = tmp_path / "ring_run"
    assert main(["train", "--config", str(config), "--out", str(run), "--no-progress"]) == 0
    out = capsys.readouterr().out
    assert f"next: highway-sumo evaluate --policy {run}" in out and "scenarios" not in out.split("run folder:")[1]
    assert main(["evaluate", "--policy", str(run), "--episodes", "1", "--out", str(tmp_path / "ev"),
                 "--no-progress"]) == 0
    assert "the ring road: return is eq. (27)" in capsys.readouterr().out


def test_a_ring_csv_is_replayed_on_the_shipped_rings_net(tmp_path):
    from highway_sumo.analysis.replay import replay

    fcd = tmp_path / "ring.csv"
    _record_a_short_ring(fcd)
    metrics, _ = replay(fcd, tmp_path / "r", animate=False, from_s=1.0)
    assert metrics["ring"]["cars"] == 22 and metrics["ring"]["ring_length_m"] == pytest.approx(260.0, abs=1.0)


@pytest.mark.skipif(not Path("/proc").is_dir(), reason="prctl is Linux's")
def test_no_planner_process_outlives_an_evaluation_killed_by_sigkill(tmp_path):
    proc = subprocess.Popen([sys.executable, "-m", "highway_sumo.cli", "evaluate", "--policy", "lookahead",
                             "--episodes", "4", "--workers", "2", "--out", str(tmp_path / "out"), "--no-progress",
                             "--set", "simulation.episode_s=20"], stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL, start_new_session=True)
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and len(_group(proc.pid)) < 4:  # the command, a helper, their planners
        time.sleep(0.2)
    assert len(_group(proc.pid)) >= 4, "the planners never started"
    proc.kill()  # the parent alone, as the OOM killer does
    proc.wait()
    deadline = time.monotonic() + 3
    while time.monotonic() < deadline and _group(proc.pid):
        time.sleep(0.1)
    assert not _group(proc.pid)


def _group(pgid: int) -> list[int]:
    """The live processes of process group ``pgid`` (zombies are already dead)."""
    alive = []
    for entry in Path("/proc").iterdir():
        try:
            fields = (entry / "stat").read_text().rsplit(")", 1)[1].split()
        except (OSError, IndexError):
            continue
        if fields[0] != "Z" and int(fields[2]) == pgid:
            alive.append(int(entry.name))
    return alive


FORK_PROBE = """
import os, sys, time
from highway_sumo import interrupts
me = os.getpid()
pid = os.fork()
if pid == 0:  # as the planner's rollouts are made (agents/lookahead.py)
    if sys.argv[1] == "ends":
        interrupts.end_with_forking_parent(me)
    time.sleep(30)
    os._exit(0)
print(pid, flush=True)
time.sleep(30)
"""


@pytest.mark.skipif(not Path("/proc").is_dir(), reason="prctl is Linux's")
@pytest.mark.parametrize("asked, outlives", [("ends", False), ("does not ask", True)])
def test_a_fork_that_asks_ends_with_its_killed_parent(tmp_path, asked, outlives):
    script = tmp_path / "probe.py"
    script.write_text(FORK_PROBE)
    proc = subprocess.Popen([sys.executable, str(script), asked], stdout=subprocess.PIPE, text=True)
    child = int(proc.stdout.readline())
    proc.kill()
    proc.wait()
    time.sleep(1.5)
    alive = _alive(child)
    if alive:
        os.kill(child, signal.SIGKILL)
    assert alive == outlives  # the control: without asking, the fork goes on


def _alive(pid: int) -> bool:
    try:
        state = (Path("/proc") / str(pid) / "stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"
