"""The SUMO network and vehicle-type files: generated from the config, checked by sumolib."""

import sumolib

from highway_sumo.config import EnvConfig, make_config
from highway_sumo.sim.sumo_files import (
    REPO_NET_DIR, build_network, gui_config, network_sources, routes_xml, scenario_files, strip_generated_header,
)


def test_committed_sources_match_the_config():
    config = EnvConfig()
    for name, text in network_sources(config.road).items():
        assert (REPO_NET_DIR / name).read_text() == text, f"sumo_net/{name} is stale: run highway-sumo build-net"
    assert (REPO_NET_DIR / "highway.rou.xml").read_text() == routes_xml(config)
    assert (REPO_NET_DIR / "highway.sumocfg").read_text() == gui_config(config.simulation.step_s)


def test_committed_net_matches_a_fresh_netconvert_build(tmp_path):
    fresh = build_network(EnvConfig().road, tmp_path)
    committed = REPO_NET_DIR / "highway.net.xml"
    assert strip_generated_header(fresh.read_text()) == strip_generated_header(committed.read_text())


def test_a_rebuild_of_the_same_road_leaves_the_net_file_alone(tmp_path):
    """build-net on an unchanged road must not rewrite a tracked net for netconvert's date alone."""
    first = build_network(EnvConfig().road, tmp_path).read_text()
    (tmp_path / "highway.net.xml").write_text(first.replace("generated on", "generated earlier on", 1))
    build_network(EnvConfig().road, tmp_path)
    assert "generated earlier on" in (tmp_path / "highway.net.xml").read_text()
    build_network(make_config(road={"lanes": 2}).road, tmp_path)  # another road: rewritten
    assert "generated earlier on" not in (tmp_path / "highway.net.xml").read_text()


def test_paper_net_has_three_lanes_of_the_road_length():
    net = sumolib.net.readNet(str(REPO_NET_DIR / "highway.net.xml"))
    edge = net.getEdge("highway")
    assert len(edge.getLanes()) == 3
    assert abs(edge.getLength() - 5000.0) < 1e-6
    assert all(abs(lane.getWidth() - 4.0) < 1e-9 for lane in edge.getLanes())


def test_other_roads_build_into_the_cache_not_the_repo(tmp_path, monkeypatch):
    monkeypatch.setenv("HIGHWAY_SUMO_CACHE", str(tmp_path))
    config = make_config(road={"lanes": 4, "length_m": 1500.0})
    files = scenario_files(config)
    assert tmp_path in files.net.parents and REPO_NET_DIR not in files.net.parents
    net = sumolib.net.readNet(str(files.net))
    assert len(net.getEdge("highway").getLanes()) == 4
    assert scenario_files(EnvConfig()).net == REPO_NET_DIR / "highway.net.xml"


def test_idm_parameters_reach_the_vehicle_types():
    text = routes_xml(EnvConfig())
    for attr in ('carFollowModel="IDM"', 'accel="6"', 'decel="5"', 'tau="1.5"', 'minGap="5"', 'delta="4"',
                 'length="5"', 'width="2"'):
        assert attr in text
