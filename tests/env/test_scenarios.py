"""The scenario library: logical scenarios, their samples, and the training mix."""

import numpy as np
import pytest
import yaml

from highway_sumo.config import EnvConfig, ScenarioMixConfig, make_config
from highway_sumo.env.scenario_mix import ScenarioMix
from highway_sumo.env.scenarios import (
    PARAMETERS, SCENARIO_DIR, load_scenario, load_scenarios, sample, scenario_config, scenario_names,
)
from highway_sumo.errors import ConfigError

FAMILIES = {"decelerating_leader", "cut_in", "cut_out", "stopped_vehicle", "fast_approach", "queue_end",
            "mixed_speeds"}


def test_every_family_ships_and_every_sample_is_a_valid_scenario():
    scenarios = load_scenarios()
    assert {s.family for s in scenarios} == FAMILIES == set(PARAMETERS)
    for s in scenarios:
        for k in range(20):
            scenario_config(EnvConfig(), sample(s, k))  # validates actors: on the road, apart, adjacent lanes


def test_a_sample_replays_exactly_and_samples_differ():
    s = load_scenario("cut_in")
    assert sample(s, 3) == sample(s, 3)
    assert sample(s, 3).parameters != sample(s, 4).parameters
    for key, value in sample(s, 3).parameters.items():
        spec = s.parameters[key]
        assert value in spec["choices"] if isinstance(spec, dict) else spec[0] <= value <= spec[1]


def test_a_scenario_sets_the_scenario_and_keeps_the_policy_s_view():
    trained = make_config(observation={"layout": "lanes"}, ego={"target_speeds_mps": [0.0, 10.0, 20.0, 30.0]},
                          traffic={"vehicles": 12})
    concrete = sample(load_scenario("stopped_vehicle"), 0)
    config = scenario_config(trained, concrete)
    assert config.observation.layout == "lanes" and config.ego.target_speeds_mps == (0.0, 10.0, 20.0, 30.0)
    assert config.traffic.source == "scripted" and config.traffic.actors[0].id == "stopped"
    assert config.simulation.episode_s == 20.0


def test_bad_scenario_files_name_the_problem(tmp_path):
    good = yaml.safe_load((SCENARIO_DIR / "stopped_vehicle.yaml").read_text())
    cases = {
        "missing": ({k: v for k, v in good["parameters"].items() if k != "distance_m"}, "missing \\['distance_m'\\]"),
        "unknown": (dict(good["parameters"], speed=[1, 2]), "unknown \\['speed'\\]"),
        "reversed": (dict(good["parameters"], distance_m=[200, 60]), "parameters.distance_m"),
        "choices": (dict(good["parameters"], neighbours={"choice": [0]}), "parameters.neighbours"),
    }
    for name, (parameters, message) in cases.items():
        path = tmp_path / f"{name}.yaml"
        path.write_text(yaml.safe_dump(dict(good, parameters=parameters)))
        with pytest.raises(ConfigError, match=message):
            load_scenario(path)
    with pytest.raises(ConfigError, match="neither a scenario file nor a shipped scenario"):
        load_scenario("no_such_scenario")
    assert "cut_out" in scenario_names()


@pytest.mark.parametrize("family, change, message", [
    ("stopped_vehicle", {"distance_m": [-50.0, -10.0]}, r"parameters.distance_m: -50.0 must be in \[0, 3000\]"),
    ("queue_end", {"cars_per_lane": {"choices": [-2]}}, r"parameters.cars_per_lane: -2 must be in \[1, 20\]"),
    ("cut_in", {"start_s": [25.0, 30.0]}, r"parameters.start_s: 25.0 must be before the sample's end"),
    ("cut_in", {"side": {"choices": ["up"]}}, r"parameters.side: 'up' is not one of left, right"),
    ("decelerating_leader", {"neighbours": {"choices": ["two"]}}, r"parameters.neighbours: 'two' is not a number"),
    ("decelerating_leader", {"neighbours": {"choices": [5]}}, r"parameters.neighbours: 5 must be in \[0, 2\]"),
    ("cut_out", {"ego_speed_mps": [-5.0, 10.0]}, r"parameters.ego_speed_mps: -5.0 must be in"),
    ("queue_end", {"restarts": {"choices": [1]}}, r"parameters.restarts: 1 is not true or false"),
])
def test_parameters_that_would_make_a_sample_vacuous_are_refused(tmp_path, family, change, message):
    data = yaml.safe_load((SCENARIO_DIR / f"{family}.yaml").read_text())
    data["parameters"].update(change)
    path = tmp_path / "mine.yaml"
    path.write_text(yaml.safe_dump(data))
    with pytest.raises(ConfigError, match=message):
        load_scenario(path)


def test_a_scenario_name_cannot_leave_its_folder(tmp_path):
    data = yaml.safe_load((SCENARIO_DIR / "cut_in.yaml").read_text())
    for name in ("../../evil", "a/b", ".hidden"):
        path = tmp_path / "named.yaml"
        path.write_text(yaml.safe_dump(dict(data, name=name)))
        with pytest.raises(ConfigError, match="it names files"):
            load_scenario(path)
    with pytest.raises(ConfigError, match=r"expected \[low, high\] finite numbers with low <= high, or \{choices: "
                                          r"\[\.\.\.\]\}$"):
        path.write_text(yaml.safe_dump(dict(data, parameters=dict(data["parameters"], start_s="soon"))))
        load_scenario(path)


@pytest.mark.parametrize("name", sorted(FAMILIES))
def test_every_family_plays_in_sumo(make_env, name):
    """Every vehicle is on the road at t = 0 where the sample put it (the env checks), and it runs."""
    concrete = sample(load_scenario(name), 0)
    env = make_env(scenario_config(EnvConfig(), concrete), measure_safety=True, **{"ego.driver": "reference"})
    env.reset(seed=concrete.seed)
    expected = len(concrete.overrides["traffic"].get("actors", [])) or env.config.traffic.vehicles
    assert len(env.sim.traci.vehicle.getIDList()) == expected + 1
    for _ in range(3):
        obs, reward, terminated, truncated, info = env.step(1)
    assert set(info["safety"]) == {"min_ttc_s", "min_gap_m", "ego_max_braking_mps2", "forced_braking_mps2", "fault",
                                   "rear_braking_mps2", "min_rear_ttc_s", "max_jerk_mps3"}


def test_desired_speeds_unlike_the_initial_ones_place_every_car(make_env):
    """The safe start used to ask for an endless gap behind a car faster than its desired speed:
    "19 of 30 cars do not fit on the road: the last would start at 116658219 m"."""
    env = make_env(traffic={"desired_speed_mps": [16.0, 30.0]})
    for seed in range(5):
        env.reset(seed=seed)
        plan = env.sim.traffic_plan
        assert len(plan) == 30 and max(c.position for c in plan) < 1500


def test_start_at_desired_speed(make_env):
    env = make_env(traffic={"desired_speed_mps": [16.0, 30.0], "start_at_desired_speed": True})
    env.reset(seed=0)
    assert all(c.speed == c.desired_speed for c in env.sim.traffic_plan)


def test_the_mix_draws_scenarios_from_the_seed():
    mix = ScenarioMix(EnvConfig(), ScenarioMixConfig(share=0.5, scenarios=("cut_in", "queue_end")))
    try:
        labels = [mix.episode_config(seed)[1] for seed in range(200)]
        share = np.mean([label != "" for label in labels])
        assert 0.35 < share < 0.65
        assert {label.rsplit("_", 1)[0] for label in labels if label} == {"cut_in", "queue_end"}
        assert labels == [mix.episode_config(seed)[1] for seed in range(200)]
        seed = labels.index(next(label for label in labels if label))
        obs, info = mix.reset(seed=seed)
        assert mix.unwrapped.config.traffic.source == "scripted" and obs.shape == mix.observation_space.shape
        mix.reset(seed=labels.index(""))
        assert mix.unwrapped.config.traffic.source == "idm_mobil"
    finally:
        mix.close()


def test_a_mix_needs_scenarios():
    with pytest.raises(ValueError, match="needs at least one scenario"):
        ScenarioMixConfig(share=0.3)
