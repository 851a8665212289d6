"""The road frame of a network: built-in nets compiled by netconvert, lanes lined up across edges."""

import math

import pytest

from highway_sumo.config import make_config
from highway_sumo.errors import ConfigError
from highway_sumo.sim.sumo_files import scenario_files
from highway_sumo.sim.road.network import NetworkRoad

FLOWS = {"merge": [{"route": ["main_in", "merge", "main_out"], "vehicles_per_hour": 1000}],
         "lane_drop": [{"route": ["before", "after"], "vehicles_per_hour": 1000}],
         "exit": [{"route": ["approach", "decel", "main_out"], "vehicles_per_hour": 1000}]}


def network_config(network: str, **road):
    return make_config(road={"network": network, "length_m": 2000.0, **road},
                       traffic={"source": "flows", "flows": FLOWS[network]})


def test_merge_lanes_line_up_across_edges():
    road = NetworkRoad(scenario_files(network_config("merge")).net, ("main_in", "merge", "main_out"), 4.0)
    assert road.lanes == 4  # the acceleration lane is road lane 0 and the main road's lanes 1..3 everywhere
    where = road.lanes_by_id
    assert [where[f"main_in_{i}"].road_lane for i in range(3)] == [1, 2, 3]
    assert [where[f"merge_{i}"].road_lane for i in range(4)] == [0, 1, 2, 3]
    assert [where[f"main_out_{i}"].road_lane for i in range(3)] == [1, 2, 3]
    assert where["ramp_0"].road_lane == 0
    # positions add up along the route; the ramp ends where the merge edge begins
    assert (where["main_in_0"].offset, where["merge_0"].offset, where["main_out_0"].offset) == (0.0, 600.0, 850.0)
    ramp = road.lane_spans[0]
    assert any(math.isclose(end, 600.0) for _, end in ramp) and any(math.isclose(end, 850.0) for _, end in ramp)
    assert (where["merge_1"].lowest, where["merge_1"].highest) == (0, 3)
    assert (where["main_out_1"].lowest, where["main_out_1"].highest) == (1, 3)
    assert road.length == 2000.0 and road.destination == 1950.0


def test_lane_drop_and_exit_frames():
    drop = NetworkRoad(scenario_files(network_config("lane_drop")).net, ("before", "after"), 4.0)
    assert [drop.lanes_by_id[f"after_{i}"].road_lane for i in range(2)] == [1, 2]
    assert drop.lane_spans[0] == [(0.0, 600.0)]  # the dropped lane ends at the junction
    exit_road = NetworkRoad(scenario_files(network_config("exit")).net, ("approach", "decel", "exit"), 4.0)
    assert exit_road.lanes_by_id["exit_0"].road_lane == 0 and exit_road.lanes_by_id["approach_0"].road_lane == 1
    assert exit_road.lanes_by_id["main_out_0"].offset == 850.0  # beside the route, after the diverge


def test_a_route_that_does_not_connect_is_refused_by_name():
    net = scenario_files(network_config("merge")).net
    with pytest.raises(ConfigError, match="no lane of edge 'main_out' leads to 'ramp'"):
        NetworkRoad(net, ("main_out", "ramp"), 4.0)
    with pytest.raises(ConfigError, match="'nowhere' is not in"):
        NetworkRoad(net, ("main_in", "nowhere"), 4.0)


def test_network_config_errors_name_the_key(tmp_path):
    with pytest.raises(ConfigError, match="net_file"):
        make_config(road={"network": "file"}, traffic={"source": "flows", "flows": FLOWS["merge"]})
    with pytest.raises(ConfigError, match="go together"):
        make_config(road={"network": "merge"})
    with pytest.raises(ConfigError, match="flows or a routes_file"):
        make_config(road={"network": "merge"}, traffic={"source": "flows"})
    missing = make_config(road={"network": "file", "net_file": str(tmp_path / "none.net.xml"), "ego_route": ["a"]},
                          traffic={"source": "flows", "flows": [{"route": ["a"], "vehicles_per_hour": 100}]})
    with pytest.raises(ConfigError, match="road.net_file: no such file"):
        scenario_files(missing)


@pytest.mark.parametrize("network", ["straight", "merge"])
def test_every_road_offers_the_road_protocol(network):
    """Callers never ask which road they have (sim/road/frame.py's ``Road``): each offers all of it."""
    from highway_sumo.sim.road.frame import Road, StraightRoad

    if network == "straight":
        road = StraightRoad(make_config())
    else:
        road = NetworkRoad(scenario_files(network_config("merge")).net, ("main_in", "merge", "main_out"), 4.0)
    members = {name for name in vars(Road) if not name.startswith("_")} | set(Road.__annotations__)
    missing = sorted(name for name in members if not hasattr(road, name))
    assert not missing, missing
    if network == "straight":  # no lane of the straight road ends, and it has one edge
        assert road.lane_ends(None, "ego") == {k: (math.inf, 0) for k in range(3)}
        assert not road.entered_edge(None, "ego")
