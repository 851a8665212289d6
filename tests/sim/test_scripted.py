"""Scripted actors, the safety measures and the competent driver, on real SUMO."""

import math

import pytest

from highway_sumo.env.episode import run_episode
from highway_sumo.errors import ConfigError
from highway_sumo.sim.safety import collision_fault

EGO = {"initial_speed_mps": [20.0, 20.0], "start_position_m": 200.0, "start_lane": 1}


def scripted(*actors, seconds=10.0, **ego):
    return {"traffic": {"source": "scripted", "actors": list(actors)}, "ego": dict(EGO, **ego),
            "simulation": {"episode_s": seconds}}


def test_a_scripted_actor_brakes_as_told_and_changes_lane_over_its_duration(make_env):
    env = make_env(**scripted(
        {"id": "lead", "lane": 1, "position_m": 60.0, "speed_mps": 20.0,
         "speed_changes": [{"at_s": 1.0, "speed_mps": 5.0, "rate_mps2": 5.0}]},
        {"id": "mover", "lane": 2, "position_m": -40.0, "speed_mps": 20.0,
         "lane_changes": [{"at_s": 0.5, "lane": 1, "duration_s": 3.0}]}))
    env.reset(seed=0)
    v, sim = env.sim.traci.vehicle, env.sim
    speeds, lanes = [], []
    for _ in range(100):  # 5 s at 20 Hz
        sim.advance(1)
        speeds.append(v.getSpeed("lead"))
        lanes.append(v.getLaneIndex("mover"))
    assert speeds[15] == pytest.approx(20.0)  # t = 0.8 s: not yet braking
    assert speeds[39] == pytest.approx(20.0 - 5.0 * 1.0, abs=0.3)  # t = 2 s: 1 s of braking at 5 m/s2
    assert speeds[-1] == pytest.approx(5.0)  # then holds its new speed
    # the lane index switches halfway through the lateral movement: 0.5 s + 1.5 s
    switch = lanes.index(1) + 1
    assert 1.9 <= switch * 0.05 <= 2.2
    assert "mover" not in sim.maneuvers


def test_actors_are_checked_at_the_config(make_env):
    with pytest.raises(ConfigError, match="overlaps the ego"):
        make_env(**scripted({"id": "a", "lane": 1, "position_m": 2.0, "speed_mps": 20.0}))
    with pytest.raises(ConfigError, match="not to an adjacent lane"):
        make_env(**scripted({"id": "a", "lane": 0, "position_m": 30.0, "speed_mps": 20.0,
                             "lane_changes": [{"at_s": 1.0, "lane": 2}]}))
    with pytest.raises(ConfigError, match="off the road"):
        make_env(**scripted({"id": "a", "lane": 0, "position_m": -500.0, "speed_mps": 20.0}))


def test_idle_into_a_stopped_car_collides_and_is_the_ego_s_fault(make_env):
    env = make_env(**scripted({"id": "stopped", "lane": 1, "position_m": 45.0, "speed_mps": 0.0}),
                   measure_safety=True)
    summary, infos = run_episode(env, lambda obs, info: 1, 0)
    safety = infos[-1]["safety"]
    assert summary["collision"] and summary["collision_partner"] == "stopped"
    assert safety["fault"] == "ego" and safety["min_ttc_s"] == 0.0 and safety["min_gap_m"] == 0.0


def test_measures_of_a_safe_approach(make_env):
    """The reference stops behind a car that brakes to a standstill: it closes in (a finite TTC), keeps
    its gap, brakes, and forces nobody to brake."""
    env = make_env(**scripted({"id": "lead", "lane": 1, "position_m": 40.0, "speed_mps": 20.0,
                               "speed_changes": [{"at_s": 1.0, "speed_mps": 0.0, "rate_mps2": 4.0}]},
                              {"id": "side_l", "lane": 2, "position_m": 0.0, "speed_mps": 20.0, "driver": "idm"},
                              {"id": "side_r", "lane": 0, "position_m": 0.0, "speed_mps": 20.0, "driver": "idm"},
                              seconds=15.0, driver="reference"), measure_safety=True)
    summary, infos = run_episode(env, lambda obs, info: 1, 0)
    safety = infos[-1]["safety"]
    assert not summary["collision"]
    assert 0 < safety["min_ttc_s"] < math.inf and safety["min_gap_m"] > 2.0
    assert 3.0 < safety["ego_max_braking_mps2"] <= 5.0 + 1e-9
    assert safety["fault"] == ""


def test_forced_braking_of_the_car_the_ego_cuts_in_front_of(make_env):
    env = make_env(**scripted({"id": "behind", "lane": 2, "position_m": -12.0, "speed_mps": 24.0, "driver": "idm"}),
                   measure_safety=True)
    env.reset(seed=0)
    env.step(0)  # LANE_LEFT, 7 m in front of a faster car
    for _ in range(3):
        obs, r, term, trunc, info = env.step(1)
    assert info["safety"]["forced_braking_mps2"] > 3.0


def test_the_competent_driver_brakes_after_its_reaction_time(make_env):
    env = make_env(**scripted({"id": "lead", "lane": 1, "position_m": 40.0, "speed_mps": 20.0,
                               "speed_changes": [{"at_s": 1.0, "speed_mps": 0.0, "rate_mps2": 6.0}]},
                              driver="competent"))
    env.reset(seed=0)
    v = env.sim.traci.vehicle
    speeds = []
    for _ in range(160):
        assert env.sim.advance(1).collision is None
        speeds.append(v.getSpeed("ego"))
    # the leader brakes from t = 1 s; the driver perceives it at once and brakes 1.15 s later
    reaction = 1.0 + env.config.competent_driver.delay_s
    first_braking = next(k for k in range(1, len(speeds)) if speeds[k] < speeds[k - 1] - 1e-6) * 0.05
    assert first_braking == pytest.approx(reaction + 0.05, abs=0.11)
    assert speeds[-1] < 1.0 and env.sim.ego_lane() == 1  # stopped, in its lane


@pytest.mark.parametrize("kind, ego_collider, ego_changed, other_changed, fault", [
    ("collision", True, False, False, "ego"),  # ran into it
    ("collision", True, False, True, "other"),  # it cut in
    ("collision", False, False, False, "other"),  # rear-ended
    ("collision", False, True, False, "ego"),  # the ego cut in
    ("side", True, True, False, "ego"),
    ("side", False, False, True, "other"),
    ("side", True, True, True, "unclear"),
])
def test_fault(kind, ego_collider, ego_changed, other_changed, fault):
    assert collision_fault(kind, ego_collider, ego_changed, other_changed) == fault
