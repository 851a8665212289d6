"""The road networks beyond the straight highway, driven in real SUMO: the registered merge, lane-drop
and exit scenarios, and a network of the user's own built with netconvert."""

import subprocess

import gymnasium as gym
import numpy as np
import pytest

import highway_sumo  # noqa: F401  (registers the ids)
from highway_sumo.analysis.replay import fcd_metrics, on_road
from highway_sumo.config import load_config
from highway_sumo.env.actions import MetaAction
from highway_sumo.env.render import CAR, EGO, GRASS, PART_ROAD, ROAD
from highway_sumo.sim.fcd import _TABLE_NAMES, FcdError, read_fcd
from highway_sumo.sim.sumo_files import sumo_binary

SHORT = {"simulation": {"episode_s": 30.0}, "traffic": {"warmup_s": 20.0}}


def drive(env, seed: int, action: int = MetaAction.IDLE):
    """Steps ``action`` to the episode's end; the last info, the number of steps."""
    env.reset(seed=seed)
    for steps in range(1, 1000):
        _, _, terminated, truncated, info = env.step(action)
        if terminated or truncated:
            return info, steps
    raise AssertionError("the episode did not end")


@pytest.mark.parametrize("name", ["merge", "merge_from_ramp", "lane_drop", "exit"])
def test_the_reference_drives_each_network_without_a_collision(make_env, name):
    env = make_env(name, ego={"driver": "reference"}, **SHORT)
    for seed in (0, 1):
        info, _ = drive(env, seed)
        assert not info["collision"] and not info["stranded"]
        assert info["distance"] > 400.0


def test_the_exit_is_arrival_and_missing_it_strands_the_ego(make_env):
    reference = make_env("exit", ego={"driver": "reference"}, traffic={"warmup_s": 20.0})
    info, _ = drive(reference, 0)
    assert info["arrived"] and info["lane"] == 0  # on the off-ramp
    reference.close()
    idle = make_env("exit", ego={"start_lane": 2, "longitudinal_safety": "idm"}, traffic={"warmup_s": 20.0})
    info, steps = drive(idle, 0)  # it keeps the left lane, which leads past the exit
    assert info["stranded"] and not info["arrived"] and steps < 100
    assert 790.0 < info["distance"] + 55.0 <= 850.0  # at the end of the deceleration lane (850 m)


def test_the_mask_and_lane_changes_follow_the_lanes_of_each_edge(make_env):
    env = make_env("merge_from_ramp", ego={"initial_speed_mps": [20.0, 20.0]}, traffic={"warmup_s": 0.0})
    env.reset(seed=0)
    mask = env.unwrapped.action_mask()
    assert not mask[MetaAction.LANE_LEFT] and not mask[MetaAction.LANE_RIGHT]  # one lane on the ramp
    while env.unwrapped.sim.traci.vehicle.getRoadID("ego") != "merge":
        env.step(MetaAction.IDLE)
    mask = env.unwrapped.action_mask()
    assert mask[MetaAction.LANE_LEFT] and not mask[MetaAction.LANE_RIGHT]  # the acceleration lane is road lane 0
    _, _, _, _, info = env.step(MetaAction.LANE_LEFT)
    assert info["lane"] == 1 and env.unwrapped.sim.ego_lane_from_right() == 0  # the main road's rightmost


def test_a_lane_change_across_an_edge_boundary_keeps_its_road_lane(make_env):
    # the ego starts 20 m before the merge edge, in the main road's middle lane (road lane 2), and moves
    # right: it ends in the main road's rightmost lane (road lane 1, SUMO index 1 of the merge edge),
    # not in the acceleration lane that SUMO's index 0 of the merge edge is
    env = make_env("merge", ego={"start_position_m": 575.0, "initial_speed_mps": [20.0, 20.0]},
                   traffic={"warmup_s": 0.0})
    env.reset(seed=0)
    assert env.unwrapped.sim.ego_lane() == 2
    _, _, _, _, info = env.step(MetaAction.LANE_RIGHT)
    env.step(MetaAction.IDLE)
    assert env.unwrapped.sim.traci.vehicle.getLaneID("ego") == "merge_1" and env.unwrapped.sim.ego_lane() == 1


def test_the_frame_draws_the_deceleration_lane_where_it_exists(make_env):
    env = make_env("exit", render_mode="rgb_array", ego={"start_position_m": 560.0}, traffic={"warmup_s": 0.0})
    env.reset(seed=0)
    frame = env.render()
    renderer = env.unwrapped.renderer
    row = renderer.top + int(renderer.lane_px * 3.5)  # the middle of the bottom lane, road lane 0
    ego_x = float(env.unwrapped.sim.vehicle_table().x[0])
    column_of = lambda x: int(round((x - ego_x) * 5.0 + 0.3 * 600))  # noqa: E731 (PX_PER_M, EGO_AT)
    drawn = {tuple(frame[row, column_of(x)]) for x in (ego_x - 30, ego_x - 20)} - {CAR, EGO}
    assert drawn == {GRASS}  # before 600 m the deceleration lane is not there yet
    assert tuple(frame[row, column_of(620.0)]) in {PART_ROAD, CAR, EGO}  # a lane on part of the road: lighter
    through = renderer.top + int(renderer.lane_px * 1.5)  # the middle lane runs the whole road
    assert tuple(frame[through, column_of(ego_x - 30)]) in {ROAD, CAR, EGO}


def test_a_network_of_your_own(make_env, tmp_path):
    """A two-lane road that bends, built with netconvert from plain XML, traffic from a .rou.xml of its own."""
    (tmp_path / "my.nod.xml").write_text(
        '<nodes><node id="a" x="0" y="0"/><node id="b" x="600" y="0"/><node id="c" x="1100" y="300"/></nodes>')
    (tmp_path / "my.edg.xml").write_text(
        '<edges><edge id="straight" from="a" to="b" numLanes="2" speed="33"/>'
        '<edge id="bend" from="b" to="c" numLanes="2" speed="33" shape="600,0 900,50 1100,300"/></edges>')
    subprocess.run([str(sumo_binary("netconvert")), "-n", "my.nod.xml", "-e", "my.edg.xml", "-o", "my.net.xml"],
                   cwd=tmp_path, check=True, capture_output=True)
    (tmp_path / "my.rou.xml").write_text(
        '<routes><route id="r" edges="straight bend"/><flow id="mine" type="traffic" route="r" begin="0" '
        'end="3600" vehsPerHour="900" departLane="random" departSpeed="desired"/></routes>')
    env = make_env(None, road={"network": "file", "net_file": str(tmp_path / "my.net.xml"),
                               "ego_route": ["straight", "bend"]},
                   traffic={"source": "flows", "routes_file": str(tmp_path / "my.rou.xml"), "warmup_s": 30.0},
                   ego={"driver": "reference", "start_lane": 0}, simulation={"episode_s": 20.0},
                   fcd_output=str(tmp_path / "fcd.xml"))
    info, steps = drive(env, 3)
    road = env.unwrapped.sim.road
    assert road.lanes == 2 and road.route == ("straight", "bend")
    assert not info["collision"] and info["distance"] > 250.0
    table = env.unwrapped.sim.vehicle_table()
    assert len(table.ids) > 5 and set(np.unique(table.lane)) <= {0, 1}
    env.close()
    # the FCD read back in the road's coordinates: the same distance as the environment's
    fcd, _ = on_road(read_fcd(tmp_path / "fcd.xml"), tmp_path / "fcd.xml")
    assert fcd_metrics(fcd)["distance"] == pytest.approx(info["distance"], abs=1e-3)
    # as CSV the FCD names no net: one line that says to pass it, and with it the same distance
    as_csv = tmp_path / "fcd.csv"
    sumo_names = {ours: theirs for theirs, ours in _TABLE_NAMES.items()}  # SUMO's CSV column names
    table = read_fcd(tmp_path / "fcd.xml").drop(columns="lane_index").rename(columns=sumo_names)
    table.to_csv(as_csv, sep=";", index=False)
    with pytest.raises(FcdError, match="pass --net"):
        on_road(read_fcd(as_csv), as_csv)
    fcd, _ = on_road(read_fcd(as_csv), as_csv, tmp_path / "my.net.xml")
    assert fcd_metrics(fcd)["distance"] == pytest.approx(info["distance"], abs=1e-3)
    # an XML FCD whose net has moved says so, and not in the terms of a config key replay has not got
    moved = tmp_path / "moved.xml"
    moved.write_text((tmp_path / "fcd.xml").read_text().replace(str(tmp_path / "my.net.xml"), "/gone/my.net.xml"))
    with pytest.raises(FcdError, match="/gone/my.net.xml, which is not there"):
        on_road(read_fcd(moved), moved)


def test_check_env_passes_on_a_network():
    from gymnasium.utils.env_checker import check_env

    env = gym.make("HighwaySumo-merge-v0", sumo={"backend": "traci"}, **SHORT)
    try:
        check_env(env.unwrapped, skip_render_check=True)
    finally:
        env.close()


def test_the_shipped_network_configs_are_what_the_ids_load():
    assert load_config("merge").road.network == "merge"
    assert load_config("merge_from_ramp").road.ego_route == ("ramp", "merge", "main_out")
    assert gym.spec("HighwaySumo-exit-v0").kwargs["config"] == "exit"
    assert gym.spec("HighwaySumo-lane-drop-v0").kwargs["config"] == "lane_drop"


def test_the_lane_end_feature_sees_the_end_of_a_dropping_lane(make_env):
    features = ["presence", "x", "y", "vx", "vy", "lane_end"]
    env = make_env("lane_drop", ego={"start_lane": 0, "start_position_m": 300.0},
                   observation={"layout": "lanes", "features": features}, traffic={"warmup_s": 0.0})
    obs, _ = env.reset(seed=0)
    front = env.unwrapped.sim.ego_position()
    assert obs[0, -1] == pytest.approx((600.0 - front) / 500.0, abs=1e-4)  # the lane ends at 600 m
    straight = make_env(None, observation={"features": features})
    env.close()
    obs, _ = straight.reset(seed=0)
    assert obs[0, -1] == 1.0 and np.all(obs[1:, -1][obs[1:, 0] == 1] == 1.0)
