"""The third reliability round (issue 37): each case ends in one clear error naming the problem, or in
the correct result, with nothing half-written. Real SUMO, real files."""

from __future__ import annotations

from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import highway_sumo  # noqa: F401 - registers the env ids
from highway_sumo.config import make_config
from highway_sumo.env.highway_env import HighwaySumoEnv
from highway_sumo.errors import ConfigError, HighwaySumoError

REPO = Path(__file__).resolve().parents[1]


def _first_error(env_id: str, **overrides) -> HighwaySumoError:
    env = None
    try:
        with pytest.raises(HighwaySumoError) as caught:
            env = HighwaySumoEnv(env_id, **overrides)
            env.reset(seed=0)
            env.step(1)
    finally:
        if env is not None:
            env.close()
    return caught.value


@pytest.mark.parametrize("overrides, message", [
    ({"traffic": {"flows": [{"route": ["main_in", "main_out"], "vehicles_per_hour": 1000}]}},
     "SUMO refused the scenario while starting the episode: Vehicle 'flow0.0' has no valid route"),
    ({"traffic": {"flows": [{"route": ["main_in", "merge", "main_out"], "vehicles_per_hour": 1000,
                             "depart_lane": "7"}]}}, "Invalid departLane definition"),
    ({"road": {"destination_m": 99999}}, "road.destination_m 99999 lies beyond the end of the ego's route"),
    ({"ego": {"start_position_m": 99999}}, "ego.start_position_m 99999 puts the ego beyond edge 'main_in'"),
])
def test_a_network_scenario_sumo_cannot_play_is_one_error(overrides, message):
    assert message in str(_first_error("merge", **overrides))


def test_a_routes_file_naming_a_vehicle_ego_is_refused(tmp_path):
    routes = tmp_path / "mine.rou.xml"
    routes.write_text('<routes>\n  <route id="r" edges="main_in merge main_out"/>\n'
                      '  <vehicle id="ego" route="r" depart="0"/>\n</routes>\n')
    with pytest.raises(ConfigError, match="a <vehicle> has the id 'ego', which is the ego's own"):
        HighwaySumoEnv("merge", traffic={"routes_file": str(routes), "flows": []})


@pytest.mark.parametrize("overrides, message", [
    ({"action": {"lateral": True}}, "action: lateral belongs to type continuous or discrete"),
    ({"observation": {"type": "occupancy_grid", "features": ["presence", "x"]}}, "features belongs to type kinematics"),
    ({"observation": {"type": "occupancy_grid", "layout": "lanes"}}, "layout belongs to type kinematics"),
    ({"observation": {"type": "occupancy_grid", "grid_step_m": [0.01, 0.01]}}, "cells, more than 100,000"),
    ({"road": {"network": "file", "net_file": "x.net.xml", "ego_route": ["a"], "lanes": 4},
      "traffic": {"source": "flows", "flows": [{"route": ["a"], "vehicles_per_hour": 100}]}},
     "road.lanes applies to the straight road"),
])
def test_keys_that_would_be_ignored_are_refused(overrides, message):
    with pytest.raises(ConfigError, match=message):
        make_config(**overrides)


def test_configure_moves_the_time_limit_and_a_failed_configure_leaves_the_env_as_it_was(tmp_path):
    env = gym.make("HighwaySumo-v0", simulation={"episode_s": 3.0}, traffic={"vehicles": 4})
    try:
        env.unwrapped.configure({"simulation": {"episode_s": 6.0}})
        env.reset(seed=0)
        steps, done = 0, False
        while not done:
            _, _, terminated, truncated, _ = env.step(1)
            steps, done = steps + 1, terminated or truncated
        assert steps == 6 and env.spec.max_episode_steps == 6
        before = env.unwrapped.config
        not_a_net = tmp_path / "broken.net.xml"
        not_a_net.write_text("this is not XML")
        with pytest.raises(ConfigError, match="road.net_file"):
            env.unwrapped.configure({"road": {"network": "file", "net_file": str(not_a_net), "ego_route": ["e"]},
                                     "traffic": {"source": "flows",
                                                 "flows": [{"route": ["e"], "vehicles_per_hour": 100}]}})
        assert env.unwrapped.config == before
        env.reset(seed=1)  # still the env it was: it runs
        env.step(1)
    finally:
        env.close()


def test_a_numpy_seed_is_a_seed():
    env = HighwaySumoEnv(None, simulation={"episode_s": 2.0}, traffic={"vehicles": 4})
    try:
        _, info = env.reset(seed=np.int64(3))
        assert info["seed"] == 3
    finally:
        env.close()


def test_select_with_a_bad_scenario_file_names_it(tmp_path, capsys):
    from highway_sumo.cli import main

    bad = tmp_path / "bad.yaml"
    bad.write_text("family: cut_in\nparameters: {}\n")
    best = REPO / "models" / "best"
    assert main(["select", str(best), "--episodes", "1", "--scenario", str(bad), "--scenario-samples", "1"]) == 2
    err = capsys.readouterr().err
    assert "bad.yaml" in err and "SwigPyObject" not in err and "Traceback" not in err


def test_the_help_and_the_scenario_list_read_as_text(capsys):
    from highway_sumo.cli import main

    with pytest.raises(SystemExit):
        main(["--help"])
    assert "``" not in capsys.readouterr().out
    assert main(["scenarios", "--list"]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    cut_in = next(line for line in lines if line.startswith("cut_in "))
    assert "a slower car cuts in close in front of the ego" in cut_in and "20 s" in cut_in


def test_scenarios_refuse_a_run_trained_on_a_network_by_name(tmp_path):
    import shutil

    import yaml

    from highway_sumo.evaluation.scenarios import run_scenarios

    run = tmp_path / "merge_run"
    shutil.copytree(Path(__file__).resolve().parents[1] / "models" / "best", run,
                    ignore=shutil.ignore_patterns("evaluation*", "scenarios*"))
    config = yaml.safe_load((run / "config.yaml").read_text())
    config["env"]["road"].update(network="merge", length_m=2500.0)
    config["env"]["traffic"].update(source="flows", warmup_s=60.0,
                                    flows=[{"route": ["main_in", "merge", "main_out"], "vehicles_per_hour": 2400}])
    (run / "config.yaml").write_text(yaml.safe_dump(config))
    with pytest.raises(ConfigError, match="trained on the network 'merge'.*evaluate on its network"):
        run_scenarios([str(run)], scenarios=["cut_in"], samples=1, out_dir=tmp_path / "out")
    assert not (tmp_path / "out").exists()
