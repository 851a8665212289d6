"""Road kinds (sim/road/kind.py): each road.network a class found by its name; the weave added in one file."""

import typing

import pytest
import sumolib

from highway_sumo.config import RoadConfig, load_config
from highway_sumo.env.actions import MetaAction
from highway_sumo.env.highway_env import HighwaySumoEnv
from highway_sumo.sim.by_name import classes_by_name
from highway_sumo.sim.road.kind import road_kind, road_kinds
from highway_sumo.sim.sumo_files import EGO_ID, scenario_files


def test_every_road_network_name_has_its_kind():
    names = typing.get_args(RoadConfig.model_fields["network"].annotation)
    assert sorted(road_kinds()) == sorted(names)
    assert all(road_kinds()[name].network == name for name in names)


def test_two_classes_claiming_one_name_are_refused(tmp_path, monkeypatch):
    package = tmp_path / "kinds_pkg"
    package.mkdir()
    (package / "__init__.py").write_text("")
    (package / "a_kind.py").write_text("class A:\n    network = 'same'\n")
    (package / "b_kind.py").write_text("class B:\n    network = 'same'\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    with pytest.raises(RuntimeError, match="'same' is claimed by both A and B"):
        classes_by_name("kinds_pkg", package, "*_kind.py", "network")


def test_the_weave_network_joins_the_ramp_to_the_exit_by_one_auxiliary_lane():
    config = load_config("weave")
    net = sumolib.net.readNet(str(scenario_files(config).net))
    lanes = config.road.lanes
    weave = net.getEdge("weave")
    assert len(weave.getLanes()) == lanes + 1
    assert weave.getLength() == pytest.approx(config.road.auxiliary_lane_m, abs=0.5)
    assert [c.getFromLane().getIndex() for c in net.getEdge("ramp").getOutgoing()[weave]] == [0]
    assert [c.getFromLane().getIndex() for c in weave.getOutgoing()[net.getEdge("exit")]] == [0]
    assert road_kind(config.road).ego_route == ("main_in", "weave", "main_out")


def test_ramp_cars_weave_onto_the_main_road_and_main_road_cars_onto_the_exit():
    env = HighwaySumoEnv(load_config("weave", simulation={"episode_s": 30.0}, ego={"driver": "reference"}))
    try:
        env.reset(seed=2)
        vehicle = env.sim.traci.vehicle
        seen = set()  # (flow, edge) of every car at every policy step
        for _ in range(30):
            *_, terminated, truncated, info = env.step(MetaAction.IDLE)
            seen |= {(vid.split(".")[0], vehicle.getRoadID(vid)) for vid in vehicle.getIDList() if vid != EGO_ID}
            if terminated or truncated:
                break
        assert not info["collision"]
        assert ("flow2", "main_out") in seen  # the ramp's flow, across the weave onto the main road
        assert ("flow1", "exit") in seen  # the exiting flow, across the weave onto the off-ramp
        assert info["distance"] > 400.0  # the ego drove through the weave
    finally:
        env.close()
