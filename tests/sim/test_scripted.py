"""Scripted actors, the safety measures and the competent driver, on real SUMO."""

import math

import pytest

from highway_sumo.rollout.episode import run_episode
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


def _ego_accelerations(env, steps):
    """The ego's acceleration over each of ``steps`` simulation steps, and its speed after each."""
    v, accels, speeds = env.sim.traci.vehicle, [], [env.sim.ego_speed()]
    for _ in range(steps):
        assert env.sim.advance(1).collision is None
        speeds.append(v.getSpeed("ego"))
        accels.append((speeds[-1] - speeds[-2]) / 0.05)
    return accels, speeds[1:]


def test_the_competent_driver_brakes_as_r157_s_model_does(make_env):
    """A leader braking at 6 m/s2 from t = 1 s: 0.4 s to perceive it (the driver drives on), 0.75 s of
    reaction (the foot off the accelerator: 0.4 m/s2), then its braking builds up at 12.65 m/s3 to 0.774 g."""
    env = make_env(**scripted({"id": "lead", "lane": 1, "position_m": 50.0, "speed_mps": 20.0,
                               "speed_changes": [{"at_s": 1.0, "speed_mps": 0.0, "rate_mps2": 6.0}]},
                              driver="competent"))
    env.reset(seed=0)
    p = env.config.competent_driver
    accels, speeds = _ego_accelerations(env, 200)
    at = lambda t: accels[round(t / 0.05) - 1]  # noqa: E731 - the acceleration over the step that ends at t
    assert abs(at(1.0)) < 1e-6 and abs(at(1.0 + p.perception_time_s)) < 0.1  # cruising, then perceiving
    assert at(1.0 + p.perception_time_s + 0.3) == pytest.approx(-p.release_decel_mps2, abs=1e-6)
    braking_from = 1.0 + p.delay_s
    assert at(braking_from + 0.3) == pytest.approx(-p.jerk_mps3 * 0.3, abs=0.7)  # building up
    assert min(accels) == pytest.approx(-p.max_decel_mps2, abs=1e-6)  # 0.774 g, no more
    assert min(speeds) < 0.05 and env.sim.ego_lane() == 1  # it stopped, in its lane


def test_the_competent_driver_perceives_a_cut_in_by_its_lateral_movement(make_env):
    """A car moving in from the next lane over 2 s (2 m/s sideways) from t = 1 s, 8 m/s slower: it is seen
    once it has moved 0.375 + 0.72 m, and braked for 0.75 s later."""
    env = make_env(**scripted({"id": "cutter", "lane": 2, "position_m": 45.0, "speed_mps": 14.0,
                               "lane_changes": [{"at_s": 1.0, "lane": 1, "duration_s": 2.0}]},
                              driver="competent", initial_speed_mps=[22.0, 22.0]))
    env.reset(seed=0)
    p = env.config.competent_driver
    accels, _ = _ego_accelerations(env, 120)
    perceived = 1.0 + (p.wandering_threshold_m + p.cut_in_perception_m) / 2.0  # 1.55 s
    first_release = (next(k for k, a in enumerate(accels) if a < -0.1) + 1) * 0.05
    assert first_release == pytest.approx(perceived, abs=0.06)
    first_braking = (next(k for k, a in enumerate(accels) if a < -p.release_decel_mps2 - 0.1) + 1) * 0.05
    assert first_braking == pytest.approx(perceived + p.reaction_time_s, abs=0.11)


def test_the_lower_level_brakes_like_a_car_where_safety_asks_and_at_the_comfort_bound_otherwise(make_env):
    """A leader braking at 9 m/s2: the paper's P control stays within ego.accel_limit (and collides); the
    ACC of longitudinal_safety: idm, and the reference's IDM, brake up to ego.max_braking_mps2."""
    lead = {"id": "lead", "lane": 1, "position_m": 22.0, "speed_mps": 20.0,
            "speed_changes": [{"at_s": 0.5, "speed_mps": 0.0, "rate_mps2": 9.0}]}
    hardest = {}
    for name, overrides in {"paper": {}, "acc": {"longitudinal_safety": "idm"}, "reference": {"driver": "reference"}}.items():
        env = make_env(**scripted(lead, seconds=8.0, **overrides), measure_safety=True)
        env.reset(seed=0)
        done = False
        while not done:
            _, _, terminated, truncated, info = env.step(4)  # SLOWER: the agent asks to slow down every second
            done = terminated or truncated
        hardest[name] = (info["safety"]["ego_max_braking_mps2"], info["collision"])
        env.close()
    assert hardest["paper"][0] == pytest.approx(5.0, abs=1e-6) and hardest["paper"][1]
    for name in ("acc", "reference"):
        assert 5.5 < hardest[name][0] <= 9.0 + 1e-6 and not hardest[name][1], (name, hardest[name])


def test_the_braking_asked_of_the_car_behind_and_the_rear_time_to_collision(make_env):
    """An ego that brakes for nothing in front of an IDM car: the car behind brakes for it and closes in."""
    follower = {"id": "behind", "lane": 1, "position_m": -55.0, "speed_mps": 20.0, "driver": "idm",
                "desired_speed_mps": 25.0}
    env = make_env(**scripted(follower, seconds=6.0, target_speeds_mps=[0.0, 5.0, 10.0, 15.0, 20.0]),
                   measure_safety=True)
    env.reset(seed=0)
    done = False
    while not done:
        _, _, terminated, truncated, info = env.step(4)  # SLOWER every second, down to a standstill
        done = terminated or truncated
    safety = info["safety"]
    assert 2.0 < safety["rear_braking_mps2"] <= 9.0 + 1e-6
    assert safety["min_rear_ttc_s"] < 10.0
    assert safety["max_jerk_mps3"] > 0.0
    env.close()
    # keeping its speed asks nothing of it
    env = make_env(**scripted(follower, seconds=6.0), measure_safety=True)
    env.reset(seed=0)
    for _ in range(6):
        _, _, _, _, info = env.step(1)
    assert info["safety"]["rear_braking_mps2"] < 0.5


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


def test_rss_s_safe_speed_is_the_inverse_of_its_distance():
    from highway_sumo.config import EnvConfig
    from highway_sumo.sim.rss import Rss

    rss = Rss.of(EnvConfig())
    for gap, front in [(30.0, 25.0), (10.0, 0.0), (60.0, 10.0), (2.5, 20.0)]:
        v = rss.safe_speed(gap, front)
        assert rss.distance(v, front) == pytest.approx(gap, abs=1e-6) or v == 0.0
    assert rss.safe_speed(1.0, 0.0) == 0.0  # inside the standstill gap
    # at equal speeds the distance is the response time plus what the braking limits differ by: about 1 s at
    # 25 m/s, against IDM's 1.5 s + 5 m
    assert rss.distance(25.0, 25.0) == pytest.approx(2.0 + 0.75 * 25 + 625 / (2 * 7.59) - 625 / 18, abs=1e-9)
    assert rss.distance(25.0, 25.0) < 0.75 * (5.0 + 1.5 * 25.0)


def test_the_safety_layer_brakes_for_a_leader_that_brakes_hard_and_lets_the_agent_drive_otherwise(make_env):
    lead = {"id": "lead", "lane": 1, "position_m": 30.0, "speed_mps": 20.0,
            "speed_changes": [{"at_s": 3.0, "speed_mps": 0.0, "rate_mps2": 9.0}]}
    env = make_env(**scripted(lead, seconds=10.0, longitudinal_safety="rss"), measure_safety=True)
    env.reset(seed=0)
    speeds, done = [], False
    while not done:
        _, _, terminated, truncated, info = env.step(3)  # FASTER every second: the layer holds it back
        speeds.append(info["speed"])
        done = terminated or truncated
    assert not info["collision"] and info["safety"]["min_gap_m"] >= 2.0 - 1e-6
    assert info["safety"]["ego_max_braking_mps2"] > 5.0  # beyond the comfort bound: emergency braking
    assert max(speeds) < 25.0  # FASTER asked for more; RSS's safe speed behind the leader held it
    env.close()
    env = make_env(**scripted(seconds=4.0, longitudinal_safety="rss"))  # a free road: the agent's own speed
    env.reset(seed=0)
    for _ in range(4):
        _, _, _, _, info = env.step(3)
    assert info["speed"] > 30.0


def test_the_safety_layer_refuses_a_lane_change_into_a_follower_s_safe_distance_and_weaving(make_env):
    close_behind = {"id": "behind", "lane": 2, "position_m": -12.0, "speed_mps": 26.0, "driver": "idm"}
    env = make_env(**scripted(close_behind, seconds=6.0, lane_change_safety="mobil_and_rss"))
    _, info = env.reset(seed=0)
    assert not info["action_mask"][0]  # LANE_LEFT: inside the faster car's RSS distance
    assert info["action_mask"][2]  # LANE_RIGHT: a free lane
    env.close()
    env = make_env(**scripted(seconds=12.0, lane_change_interval_s=10.0))
    _, info = env.reset(seed=0)
    _, _, _, _, info = env.step(2)  # LANE_RIGHT
    masks = []
    for _ in range(10):
        masks.append(bool(info["action_mask"][0] or info["action_mask"][2]))
        _, _, _, _, info = env.step(1)
    assert masks[:9] == [False] * 9 and masks[-1]  # no lane change for 10 s after the last began


def test_the_safety_layer_never_closes_on_a_slower_car_beside_faster_than_it_could_shed(make_env):
    """A car 10 m/s slower, 15 m ahead in the next lane: with cut_in_caution the layer holds the ego's closing
    speed to what it could brake away (7.59 m/s2) before reaching it, in case that car cut in now."""
    slow = {"id": "slow", "lane": 2, "position_m": 15.0, "speed_mps": 15.0}
    closing = {}
    for caution in (False, True):
        env = make_env(**scripted(slow, seconds=3.0, longitudinal_safety="rss"), measure_safety=True,
                       safety_layer={"cut_in_caution": caution}, **{"ego.initial_speed_mps": [25.0, 25.0]})
        env.reset(seed=0)
        _, _, _, _, info = env.step(1)
        closing[caution] = info["speed"] - 15.0
        env.close()
    from highway_sumo.config import EnvConfig
    from highway_sumo.sim.rss import Rss

    rss = Rss.of(EnvConfig())
    assert closing[False] > 9.0  # it keeps its 25 m/s
    assert closing[True] < closing[False] - 2.0
    assert rss.cut_in_safe_speed(2.0, 15.0) == 15.0 and rss.cut_in_safe_speed(20.0, 15.0) > 15.0


def test_the_caution_with_a_speed_advantage_still_lets_the_ego_overtake(make_env):
    """cut_in_speed_advantage_mps: coming alongside a slower car in the next lane, the caution alone brings
    the ego down to that car's speed; with the advantage it keeps that much over it, and passes."""
    slow = {"id": "slow", "lane": 2, "position_m": 40.0, "speed_mps": 15.0}
    slowest = {}
    for advantage in (None, 4.0):
        env = make_env(**scripted(slow, seconds=8.0, longitudinal_safety="rss"),
                       safety_layer={"cut_in_caution": True, "cut_in_speed_advantage_mps": advantage},
                       **{"ego.initial_speed_mps": [25.0, 25.0]})
        env.reset(seed=0)
        speeds = [env.step(1)[4]["speed"] for _ in range(7)]
        slowest[advantage] = min(speeds)
        env.close()
    assert slowest[None] < 15.0 + 1.5  # the caution alone: next to no speed over the car it passes
    assert slowest[4.0] > 15.0 + 3.0  # with the advantage: it keeps about 4 m/s over it
