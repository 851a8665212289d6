from pathlib import Path

import pytest

from highway_sumo.config import EnvConfig, load_config, load_yaml, make_config
from highway_sumo.errors import ConfigError

REPO = Path(__file__).resolve().parents[1]


def test_paper_yaml_is_the_default():
    assert load_config(REPO / "configs/env/paper.yaml") == EnvConfig()


def test_paper_numbers():
    c = EnvConfig()
    assert (c.road.lanes, c.traffic.vehicles, c.traffic.placement) == (3, 30, "highway_env")
    assert c.traffic_vehicles == 30 and c.traffic.density == 1.0 and c.traffic.spacing_jitter == (0.9, 1.1)
    assert c.traffic.initial_speed_mps == (20.0, 23.0) and c.ego.initial_speed_mps == (23.0, 25.0)
    assert c.ego.max_speed_mps == 40.0 and c.simulation.episode_s == 100.0
    assert c.simulation.steps_per_action == 20 and c.simulation.max_policy_steps == 100
    assert (c.idm.a_max, c.idm.delta, c.idm.time_headway_s, c.idm.b, c.idm.d0_m) == (6, 4, 1.5, 5, 10)
    assert (c.mobil.politeness, c.mobil.b_safe, c.mobil.a_threshold) == (0.001, 2.0, 0.2)
    assert c.min_gap_m == 5.0  # 10 m centre to centre of 5 m cars


def test_unknown_key_is_named():
    with pytest.raises(ConfigError, match=r"traffic\.vehicles_per_lan: unknown key"):
        make_config({"traffic": {"vehicles_per_lan": 3}})


def test_placement_keys_must_match_the_placement():
    with pytest.raises(ConfigError, match="vehicles_per_lane applies to placement per_lane"):
        make_config(traffic={"vehicles_per_lane": 3})
    with pytest.raises(ConfigError, match="placement per_lane needs vehicles_per_lane"):
        make_config(traffic={"placement": "per_lane"})
    assert make_config(traffic={"placement": "per_lane", "vehicles_per_lane": 3}).traffic_vehicles == 9


def test_out_of_range_value_is_named():
    with pytest.raises(ConfigError, match=r"road\.lanes"):
        make_config(**{"road.lanes": 0})


def test_cross_field_error_is_named():
    with pytest.raises(ConfigError, match="preferred_lane"):
        make_config(ego={"preferred_lane": 5})
    with pytest.raises(ConfigError, match="policy_period_s"):
        make_config(simulation={"policy_period_s": 0.33})


def test_overrides_nested_and_dotted():
    c = make_config({"traffic": {"vehicles": 12}}, **{"ego.max_speed_mps": 35.0,
                                                              "ego": {"target_speeds_mps": [20, 30]}})
    assert c.traffic.vehicles == 12 and c.ego.max_speed_mps == 35 and c.ego.target_speeds_mps == (20, 30)


def test_bad_yaml_names_file_and_line(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("road:\n  lanes: 3\n traffic: [\n")
    with pytest.raises(ConfigError, match=r"bad\.yaml: line \d+"):
        load_yaml(bad)
    with pytest.raises(ConfigError, match="cannot read"):
        load_yaml(tmp_path / "missing.yaml")


def test_agent_config_inherits_from_its_base(tmp_path):
    from highway_sumo.config import load_agent_config

    base, _ = load_agent_config(REPO / "configs/agent/ddqn.yaml")
    child, env = load_agent_config(REPO / "configs/agent/ddqn_gamma95.yaml")
    assert child.dqn.gamma == 0.95 and child.name == "ddqn_gamma95"
    assert child.model_copy(update={"name": base.name, "dqn": base.dqn}) == base and env == EnvConfig()
    sub = tmp_path / "mine.yaml"  # a base in another folder; its env path still resolves
    sub.write_text(f"base: {REPO / 'configs/agent/ddqn.yaml'}\nname: mine\ntraining:\n  episodes: 7\n")
    mine, env = load_agent_config(sub)
    assert mine.training.episodes == 7 and mine.dqn == base.dqn and env == EnvConfig()
    loop = tmp_path / "loop.yaml"
    loop.write_text("base: loop.yaml\n")
    with pytest.raises(ConfigError, match="includes itself"):
        load_agent_config(loop)


@pytest.mark.parametrize("section,key,value", [("traffic", "vehicles", True), ("traffic", "vehicles", 3.5),
                                               ("reward", "normalise", "yes"), ("road", "lanes", "3")])
def test_counts_and_switches_take_no_look_alikes(section, key, value):
    with pytest.raises(ConfigError, match=rf"{section}\.{key}"):
        make_config({section: {key: value}})


def test_scenario_of_leaves_out_what_only_the_agent_has():
    from highway_sumo.config import road_and_traffic_of

    agent_side = make_config(observation={"layout": "lanes"}, ego={"target_speeds_mps": [20, 30]},
                             reward={"headway_weight": 0.5})
    assert road_and_traffic_of(agent_side) == road_and_traffic_of(EnvConfig())
    assert road_and_traffic_of(make_config(traffic={"density": 2.0})) != road_and_traffic_of(EnvConfig())


def test_a_user_yaml_anywhere_names_shipped_configs(tmp_path):
    """``base: ddqn`` and ``env: {config: dense}`` in a YAML outside the repository are shipped names;
    a path relative to the YAML still works."""
    from highway_sumo.config import load_agent_config

    mine = tmp_path / "mine.yaml"
    mine.write_text("base: ddqn\nname: mine\nenv:\n  config: dense\ntraining:\n  episodes: 7\n")
    agent, env = load_agent_config(mine)
    ddqn, _ = load_agent_config("ddqn")
    assert agent.dqn == ddqn.dqn and agent.training.episodes == 7 and env == load_config("dense")
    (tmp_path / "sub").mkdir()
    child = tmp_path / "sub" / "child.yaml"
    child.write_text("base: ../mine.yaml\nname: child\n")
    assert load_agent_config(child)[1] == env
    child.write_text("base: no_such_agent\n")
    with pytest.raises(ConfigError, match="'no_such_agent' is neither a config file nor a shipped agent config"):
        load_agent_config(child)


def test_a_bad_override_is_blamed_on_the_overrides_not_the_file():
    with pytest.raises(ConfigError, match=r"overrides of paper.yaml \(traffic\)\): traffic.vehicle: unknown key"):
        load_config("paper", traffic={"vehicle": 3})


def test_the_default_adaptability_scenario_is_valid(tmp_path):
    from highway_sumo.config import ExperimentConfig, load_experiment_config

    assert load_config(**ExperimentConfig().adaptability).traffic.vehicles == 40
    bad = tmp_path / "exp.yaml"
    bad.write_text(f"methods: {{ddqn: {REPO / 'configs/agent/ddqn.yaml'}}}\nadaptability: {{traffic: {{vehicle: 3}}}}\n")
    with pytest.raises(ConfigError, match="adaptability.*traffic.vehicle: unknown key"):
        load_experiment_config(bad)
