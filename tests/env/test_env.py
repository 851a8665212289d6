"""The Gymnasium environment: API, determinism, reward, seeding, FCD, reference model."""

import gymnasium as gym
import numpy as np
import pytest
import sumolib
from gymnasium.utils.env_checker import check_env

import highway_sumo
from highway_sumo.env.actions import MetaAction
from highway_sumo.env.highway_env import HighwaySumoEnv
from highway_sumo.errors import ConfigError, SumoError
from highway_sumo.sim.scene import check_all_inserted


def test_gym_make_with_overrides():
    env = gym.make(highway_sumo.ENV_ID, traffic={"vehicles": 6})
    try:
        obs, info = env.reset(seed=0)
        assert env.unwrapped.config.traffic.vehicles == 6
        assert obs.shape == (6, 5) and obs.dtype == np.float32
    finally:
        env.close()


def test_gymnasium_check_env(make_env):
    check_env(make_env(), skip_render_check=True)


def test_all_vehicles_present_after_reset(make_env):
    env = make_env()
    env.reset(seed=11)
    ids = env.sim.traci.vehicle.getIDList()
    assert len(ids) == 3 * 10 + 1 and "ego" in ids
    v = env.sim.traci.vehicle
    ego_x = v.getLanePosition("ego")
    assert all(v.getLanePosition(i) > ego_x for i in ids if i != "ego"), "all ahead of the ego"
    assert v.getLaneIndex("ego") == 1 and 23.0 <= v.getSpeed("ego") <= 25.0
    speeds = [v.getSpeed(i) for i in ids if i != "ego"]
    assert min(speeds) >= 20.0 and max(speeds) <= 23.0


def test_traffic_that_does_not_fit_fails_loudly(make_env):
    env = make_env(road={"length_m": 300.0})  # 10 cars per lane cannot fit on 300 m
    with pytest.raises(SumoError, match="do not fit on the road.*road.length_m"):
        env.reset(seed=0)


def test_vehicle_missing_after_reset_fails_loudly(make_env):
    env = make_env(traffic={"vehicles": 6})
    env.reset(seed=0)
    env.sim.traci.vehicle.remove("car4")  # as if SUMO had refused to insert it
    with pytest.raises(SumoError, match=r"did not insert 1 of 7 vehicles.*car4"):
        check_all_inserted(env.sim)


def _rollout(env, seed, actions):
    obs, _ = env.reset(seed=seed)
    trace = [obs]
    for a in actions:
        obs, reward, terminated, truncated, info = env.step(a)
        trace.append(np.append(obs.ravel(), [reward, info["speed"], info["distance"]]))
        if terminated or truncated:
            break
    return trace


def test_same_seed_same_actions_same_trajectory_bit_for_bit(make_env):
    env = make_env()
    actions = [int(a) for a in np.random.default_rng(5).integers(5, size=40)]
    a, b = _rollout(env, 7, actions), _rollout(env, 7, actions)
    assert len(a) == len(b)
    assert all(np.array_equal(x, y) for x, y in zip(a, b))


def test_different_seeds_different_traffic(make_env):
    env = make_env()
    o1, _ = env.reset(seed=1)
    o2, _ = env.reset(seed=2)
    assert not np.array_equal(o1, o2)


def test_observation_rows_are_nearest_first(make_env):
    env = make_env()
    obs, _ = env.reset(seed=0)
    assert obs[0, 0] == 1.0 and obs[0, 2] == pytest.approx(0.5)  # the ego, in the middle lane
    dx = obs[1:, 1]
    assert np.all(obs[1:, 0] == 1.0) and np.all(np.diff(np.abs(dx)) >= 0)
    assert np.all(np.abs(obs) <= 1.0)


def test_absolute_differences_option(make_env):
    env = make_env(observation={"absolute_differences": True})
    obs, _ = env.reset(seed=0)
    assert np.all(obs[1:, 1] >= 0) and np.all(obs[1:, 3] >= 0)


def test_truncates_after_100_seconds(make_env):
    env = make_env(traffic={"vehicles": 0})
    env.reset(seed=0)
    for k in range(100):
        _, _, terminated, truncated, info = env.step(MetaAction.IDLE)
        assert not terminated
        assert truncated == (k == 99)
    assert info["time"] == pytest.approx(100.0)


def test_arrival_terminates_and_credits_the_remaining_steps(make_env):
    env = make_env(traffic={"vehicles": 0}, road={"length_m": 400.0}, ego={"initial_speed_mps": [25, 25]})
    env.reset(seed=0)
    for k in range(100):
        _, reward, terminated, truncated, info = env.step(MetaAction.IDLE)
        if terminated:
            break
    assert info["arrived"] and not info["collision"] and not truncated
    remaining = 100 - (k + 1)
    assert info["arrival_bonus"] == pytest.approx(info["normalised_reward"] * remaining)
    assert reward == pytest.approx(info["normalised_reward"] * (remaining + 1))


def test_fcd_output_is_written(make_env, tmp_path):
    path = tmp_path / "fcd_{episode}.xml"
    env = make_env(fcd_output=path, traffic={"vehicles": 6})
    env.reset(seed=0)
    for _ in range(3):
        env.step(MetaAction.IDLE)
    env.close()
    rows = list(sumolib.xml.parse_fast(str(tmp_path / "fcd_1.xml"), "vehicle", ["id", "x", "speed"]))
    assert {r.id for r in rows} == {"ego", *(f"car{k}" for k in range(6))}
    assert len([r for r in rows if r.id == "ego"]) == 3 * 20 + 1


def test_second_environment_in_one_process_falls_back_to_traci(make_env):
    make_env()
    with pytest.warns(UserWarning, match="already runs this process's one simulation"):
        assert make_env().sim.session.backend == "traci"


def test_closed_env_frees_libsumo(make_env):
    env = make_env()
    env.close()
    make_env().reset(seed=0)


def test_bad_override_raises_one_named_error():
    with pytest.raises(ConfigError, match="ego.max_speed_mps"):
        HighwaySumoEnv(ego={"max_speed_mps": -1})


def test_reference_model_drives_through_the_same_env(make_env):
    env = make_env(ego={"driver": "reference"})
    env.reset(seed=4)
    infos = []
    done = False
    while not done:
        _, _, terminated, truncated, info = env.step(MetaAction.SLOWER)  # ignored by the reference
        infos.append(info)
        done = terminated or truncated
    assert len(infos) == 100 and not infos[-1]["collision"]
    assert {i["action"] for i in infos} <= set(range(5))
    assert np.mean([i["speed"] for i in infos]) > 15.0  # it drives; SLOWER would have crawled at 10 m/s


def test_lc2013_traffic_option_runs(make_env):
    env = make_env(mobil={"model": "lc2013"})
    env.reset(seed=0)
    for _ in range(5):
        env.step(MetaAction.IDLE)


def test_lanes_layout_puts_each_neighbour_in_its_slot(make_env):
    env = make_env(observation={"layout": "lanes"}, traffic={"placement": "per_lane", "vehicles_per_lane": 1, "first_gap_m": [30.0, 30.0]},
                   ego={"start_lane": 1})
    obs, _ = env.reset(seed=0)
    assert obs.shape == (7, 5)
    # leaders in the left, own and right lanes exist; nobody behind the ego
    assert list(obs[1:, 0]) == [1.0, 0.0, 1.0, 0.0, 1.0, 0.0]
    assert obs[1, 2] > 0 and obs[3, 2] == pytest.approx(0.0) and obs[5, 2] < 0  # left / own / right lateral
    assert np.all(obs[[1, 3, 5], 1] > 0)  # all ahead


def test_gap_feature_is_the_bumper_distance_and_negative_alongside(make_env):
    env = make_env(observation={"layout": "lanes", "features": ["presence", "x", "gap"], "gap_scale_m": 100.0},
                   traffic={"placement": "per_lane", "vehicles_per_lane": 1, "first_gap_m": [30.0, 30.0]})
    obs, _ = env.reset(seed=0)
    assert obs.shape == (7, 3) and obs[0, 2] == 0.0
    assert obs[3, 2] == pytest.approx(0.30, abs=1e-4)  # own lane's leader, 30 m bumper to bumper
    v = env.sim.traci.vehicle
    v.moveTo("car2_0", "highway_2", v.getLanePosition("ego") - 2.0)  # on the left, 2 m behind the ego's front
    obs = env.observer.observe(env.sim.vehicle_table(), env.sim.ego_start)
    assert obs[2, 0] == 1.0 and obs[2, 2] == pytest.approx(-0.03, abs=1e-4)  # left follower, overlapping by 3 m


def test_closing_rate_feature_is_one_over_time_to_collision(make_env):
    env = make_env(observation={"layout": "lanes", "features": ["presence", "gap", "closing_rate"], "gap_scale_m": 100.0},
                   traffic={"placement": "per_lane", "vehicles_per_lane": 1, "first_gap_m": [30.0, 30.0]})
    env.reset(seed=0)
    v = env.sim.traci.vehicle
    table = env.sim.vehicle_table()
    obs = env.observer.observe(table, env.sim.ego_start)
    leader = env.observer._lane_slots(table)[2]  # own lane's leader, 30 m ahead
    closing = table.vx[0] - table.vx[leader]
    assert obs[3, 1] == pytest.approx(0.30, abs=1e-4)
    assert obs[3, 2] == pytest.approx(np.clip(max(closing, 0.0) / 30.0, 0, 1), abs=1e-4)
    assert obs[0, 2] == 0.0
    v.moveTo("car2_0", "highway_2", v.getLanePosition("ego") - 2.0)  # alongside on the left: overlapping
    obs = env.observer.observe(env.sim.vehicle_table(), env.sim.ego_start)
    assert obs[2, 0] == 1.0 and obs[2, 2] == 1.0
    rates = env.observer._closing_rates(np.array([40.0, -25.0]), np.array([35.0, 20.0]), np.array([-7.0, 4.0]))
    assert rates == pytest.approx([0.2, 0.2])  # a leader 7 m/s slower 35 m ahead; a follower 4 m/s faster 20 m behind
    assert env.observer._closing_rates(np.array([40.0]), np.array([35.0]), np.array([3.0]))[0] == 0.0  # opening


@pytest.mark.parametrize("safety", ["none", "mobil", "mobil_and_ego"])
def test_lane_change_safety_refuses_a_lane_change_into_a_car_alongside(make_env, safety):
    env = make_env(traffic={"placement": "per_lane", "vehicles_per_lane": 1, "first_gap_m": [30.0, 30.0]},
                   ego={"start_lane": 1, "lane_change_safety": safety})
    env.reset(seed=0)
    v = env.sim.traci.vehicle
    v.moveTo("car2_0", "highway_2", v.getLanePosition("ego") - 2.0)  # on the left, alongside the ego
    v.setSpeed("car2_0", v.getSpeed("ego"))
    _, _, _, _, info = env.step(MetaAction.IDLE)
    # The right lane's car is ~30 m ahead and slower: safe for whoever follows, not for the ego itself
    # (it would brake harder than b_safe behind it).
    assert info["action_mask"][MetaAction.LANE_RIGHT] == (safety != "mobil_and_ego")
    assert info["action_mask"][MetaAction.LANE_LEFT] == (safety == "none")
    _, _, _, _, info = env.step(MetaAction.LANE_LEFT)
    if safety != "none":
        assert info["action"] == MetaAction.IDLE and info["lane_changes"] == 0 and not info["collision"]
    else:
        assert info["action"] == MetaAction.LANE_LEFT and info["lane_changes"] == 1


@pytest.mark.parametrize("safety", ["none", "idm"])
def test_longitudinal_safety_keeps_the_ego_off_its_leader(make_env, safety):
    # Own lane's leader 30 m ahead at ~21 m/s; FASTER all the way to 40 m/s, lane changes never asked.
    env = make_env(traffic={"placement": "per_lane", "vehicles_per_lane": 1, "first_gap_m": [30.0, 30.0]},
                   ego={"start_lane": 1, "longitudinal_safety": safety}, simulation={"episode_s": 20.0})
    env.reset(seed=0)
    done, infos = False, []
    while not done:
        _, _, terminated, truncated, info = env.step(MetaAction.FASTER)
        infos.append(info)
        done = terminated or truncated
    if safety == "none":
        assert infos[-1]["collision"] and infos[-1]["collision_type"] == "collision"  # the paper's ego rear-ends
    else:
        assert not any(i["collision"] for i in infos) and len(infos) == 20
        assert infos[-1]["target_speed"] == 40.0 and infos[-1]["speed"] < 25.0  # it follows, as IDM would


def test_info_has_the_same_keys_and_types_after_reset_and_step(make_env):
    # Vector envs stack infos key by key: a None at reset and a dict later breaks them.
    env = make_env(config={"traffic": {"vehicles": 6}})  # config as a dict, as highway-env users pass it
    _, first = env.reset(seed=0)
    _, _, _, _, later = env.step(MetaAction.IDLE)
    assert first.keys() == later.keys()
    for key in first:
        assert type(first[key]) is type(later[key]), key
    assert first["reward_terms"].keys() == later["reward_terms"].keys()
    assert first["collision_partner"] == "" and first["collision_type"] == ""


def test_action_masks_is_the_info_mask_and_changes_nothing(make_env):
    env = make_env(traffic={"vehicles": 0}, ego={"start_lane": 2})
    _, info = env.reset(seed=0)
    before = (env.upper.lane, env.upper.speed_index)
    assert np.array_equal(env.action_masks(), info["action_mask"]) and not env.action_masks()[MetaAction.LANE_LEFT]
    assert (env.upper.lane, env.upper.speed_index) == before


@pytest.mark.parametrize("bad", [2.5, 2.0, "1", True, 5, -1, [1, 2]])
def test_an_invalid_action_raises(make_env, bad):
    env = make_env(traffic={"vehicles": 0})
    env.reset(seed=0)
    with pytest.raises(ValueError, match="is not one of the integers 0..4"):
        env.step(bad)


def test_integer_arrays_are_valid_actions(make_env):
    env = make_env(traffic={"vehicles": 0})
    env.reset(seed=0)
    env.step(np.int64(3))
    _, _, _, _, info = env.step(np.array([4]))
    assert info["action"] == MetaAction.SLOWER


def test_stepping_a_finished_episode_raises_until_reset(make_env):
    env = make_env(traffic={"vehicles": 0}, simulation={"episode_s": 2.0})
    with pytest.raises(RuntimeError, match="call reset"):
        env.step(MetaAction.IDLE)  # never reset
    env.reset(seed=0)
    env.step(MetaAction.IDLE)
    _, _, _, truncated, _ = env.step(MetaAction.IDLE)
    assert truncated
    with pytest.raises(RuntimeError, match="no episode is running"):
        env.step(MetaAction.IDLE)
    env.reset(seed=1)
    env.step(MetaAction.IDLE)
