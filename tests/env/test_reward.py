"""Eq. (27), its normalisation, and the two traps of design.md."""

import numpy as np
import pytest

from highway_sumo.config import EnvConfig, make_config
from highway_sumo.env.actions import MetaAction
from highway_sumo.env.reward import Reward
from highway_sumo.sim.safety import SafetyRecord

R = Reward(EnvConfig())


def test_raw_terms_are_eq_27():
    t = R.terms(collided=True, speed=30.0, lane=2)
    assert t.collision == -1.0
    assert t.speed == pytest.approx(-0.1 * (30 - 40) ** 2)
    assert t.lane == pytest.approx(-0.4 * (3 - 1) ** 2)  # lane 2 is L = 3 when the rightmost is preferred


def test_normalised_step_is_in_unit_interval():
    assert R.step_reward(R.terms(False, 40.0, 0)) == pytest.approx(1.0)
    assert R.step_reward(R.terms(True, 0.0, 2)) == pytest.approx(0.0)
    mid = R.step_reward(R.terms(False, 30.0, 1))
    assert 0 < mid < 1


def test_preferred_lane_is_configurable():
    r = Reward(make_config(ego={"preferred_lane": 1}))
    assert r.terms(False, 40.0, 1).lane == 0.0 and r.terms(False, 40.0, 0).lane == pytest.approx(-0.4)


def test_raw_form_is_available_and_negative():
    r = Reward(make_config(reward={"normalise": False}))
    assert r.step_reward(r.terms(False, 25.0, 0)) == pytest.approx(-0.1 * 15**2)


def test_a_crash_scores_below_a_safe_run(make_env):
    # Same traffic, same start: IDLE at 25 m/s rear-ends the car ahead; a lane change to the empty
    # lane and driving on is safe.
    # Politeness 0: with MOBIL's z = 0.001 the car ahead may make way for an ego about to hit it.
    overrides = dict(mobil={"politeness": 0.0}, traffic={"placement": "per_lane", "vehicles_per_lane": 1, "first_gap_m": [30.0, 30.0], "initial_speed_mps": [20.0, 20.0]},
                     ego={"initial_speed_mps": [25.0, 25.0]})
    env = make_env(**overrides)

    def episode(first_actions):
        env.reset(seed=0)
        env.sim.traci.vehicle.moveTo("car0_0", "highway_0", 4000.0)  # the right lane is free
        total, k, info = 0.0, 0, {}
        while True:
            action = first_actions[k] if k < len(first_actions) else MetaAction.SLOWER
            _, r, terminated, truncated, info = env.step(action)
            total += r
            k += 1
            if terminated or truncated:
                return total, info

    crash, crash_info = episode([MetaAction.IDLE] * 100)
    safe, safe_info = episode([MetaAction.LANE_RIGHT])
    assert crash_info["collision"] and not safe_info["collision"]
    assert crash < safe


def test_raw_eq_27_pays_for_crashing(make_env):
    """The documented trap: with the raw reward, the crash above scores *higher* than the safe run."""
    env = make_env(reward={"normalise": False}, traffic={"vehicles": 0}, ego={"initial_speed_mps": [25, 25]})
    env.reset(seed=0)
    per_step = env.reward_model.step_reward(env.reward_model.terms(False, 25.0, 1))
    assert per_step < 0
    assert 5 * per_step + env.reward_model.step_reward(env.reward_model.terms(True, 25.0, 1)) > 100 * per_step


def test_headway_term_is_off_by_default_and_grows_as_the_gap_shrinks():
    assert Reward(make_config()).headway_penalty(0.2) == 0.0
    r = Reward(make_config(reward={"headway_weight": 0.5, "headway_threshold_s": 1.5}))
    assert r.headway_penalty(float("inf")) == 0.0 and r.headway_penalty(2.0) == 0.0
    assert r.headway_penalty(0.75) == pytest.approx(0.25) and r.headway_penalty(0.0) == pytest.approx(0.5)


def test_headway_term_shapes_the_reward_but_not_the_reported_one(make_env):
    # Following a car 30 m ahead at 25 m/s: a time gap of 1.2 s, inside the 1.5 s threshold.
    traffic = {"placement": "per_lane", "vehicles_per_lane": 1, "first_gap_m": [30.0, 30.0],
               "initial_speed_mps": [25.0, 25.0]}
    rewards = {}
    for weight in (0.0, 0.5):
        env = make_env(traffic=traffic, ego={"initial_speed_mps": [25.0, 25.0]}, reward={"headway_weight": weight})
        env.reset(seed=0)
        _, rewards[weight], _, _, info = env.step(MetaAction.IDLE)
        gap = env.sim.vehicle_table().ego_time_gap(env.config.vehicle.length_m)
        assert 0.5 < gap < 1.5
        assert info["normalised_reward"] == pytest.approx(rewards[0.0])
        env.close()
    assert rewards[0.5] == pytest.approx(rewards[0.0] - 0.5 * (1 - gap / 1.5), abs=1e-9)


def test_follower_time_gap_is_the_nearest_follower_in_the_ego_lane():
    from highway_sumo.sim.vehicle_table import VehicleTable
    # ego at 100 m in lane 1; followers in lane 1 at 70 m (20 m/s) and 40 m; a car alongside in lane 0.
    table = VehicleTable(ids=["ego", "a", "b", "c"], x=np.array([100.0, 70.0, 40.0, 99.0]),
                         lateral=np.zeros(4), vx=np.array([25.0, 20.0, 30.0, 25.0]), vy=np.zeros(4),
                         lane=np.array([1, 1, 1, 0]))
    assert table.follower_time_gap(5.0) == pytest.approx((100 - 5 - 70) / 20)
    assert VehicleTable(ids=["ego"], x=np.array([1.0]), lateral=np.zeros(1), vx=np.ones(1), vy=np.zeros(1),
                        lane=np.zeros(1, int)).follower_time_gap(5.0) == float("inf")
    r = Reward(make_config(reward={"follower_headway_weight": 0.4, "lane_change_cost": 0.1}))
    assert r.shaping_penalty(float("inf"), 0.75, False) == pytest.approx(0.2)
    assert r.shaping_penalty(float("inf"), float("inf"), True) == pytest.approx(0.1)


def test_lane_change_cost_is_taken_when_a_lane_change_starts(make_env):
    env = make_env(traffic={"vehicles": 0}, reward={"lane_change_cost": 0.1})
    env.reset(seed=0)
    _, idle_reward, _, _, idle = env.step(MetaAction.IDLE)
    _, change_reward, _, _, change = env.step(MetaAction.LANE_LEFT)
    assert idle["shaping"] == 0.0 and change["shaping"] == pytest.approx(0.1)
    assert change_reward == pytest.approx(change["normalised_reward"] - 0.1)
    assert idle_reward == pytest.approx(idle["normalised_reward"])
    env.close()


def test_unsafe_lane_change_cost_is_taken_only_for_an_unsafe_start(make_env):
    # Right lane: a slower car ~30 m ahead (the ego would brake harder than b_safe behind it);
    # with no traffic at all, every lane change is safe and costs nothing.
    reward = {"unsafe_lane_change_cost": 0.7}
    env = make_env(traffic={"placement": "per_lane", "vehicles_per_lane": 1, "first_gap_m": [30.0, 30.0]},
                   ego={"start_lane": 1}, reward=reward)
    env.reset(seed=0)
    _, _, _, _, idle = env.step(MetaAction.IDLE)
    _, _, _, _, unsafe = env.step(MetaAction.LANE_RIGHT)
    assert idle["shaping"] == 0.0
    assert unsafe["action"] == MetaAction.LANE_RIGHT and unsafe["shaping"] == pytest.approx(0.7)  # not refused
    empty = make_env(traffic={"vehicles": 0}, reward=reward)
    empty.reset(seed=0)
    _, _, _, _, safe = empty.step(MetaAction.LANE_LEFT)
    assert safe["action"] == MetaAction.LANE_LEFT and safe["shaping"] == 0.0


def test_time_to_collision_is_to_the_leader_closed_in_on():
    from highway_sumo.sim.vehicle_table import VehicleTable
    # ego at 100 m, 25 m/s, lane 1; leader in lane 1 at 140 m, 15 m/s; a slower car in lane 0 nearer.
    table = VehicleTable(ids=["ego", "a", "b"], x=np.array([100.0, 140.0, 110.0]), lateral=np.zeros(3),
                         vx=np.array([25.0, 15.0, 5.0]), vy=np.zeros(3), lane=np.array([1, 1, 0]))
    assert table.ego_time_to_collision(5.0) == pytest.approx((140 - 5 - 100) / 10)
    pulling_away = VehicleTable(ids=["ego", "a"], x=np.array([100.0, 140.0]), lateral=np.zeros(2),
                                vx=np.array([25.0, 30.0]), vy=np.zeros(2), lane=np.array([1, 1]))
    assert pulling_away.ego_time_to_collision(5.0) == float("inf")
    r = Reward(make_config(reward={"ttc_weight": 0.5, "ttc_threshold_s": 3.0}))
    assert r.shaping_penalty(float("inf"), float("inf"), False, ttc_s=1.5) == pytest.approx(0.25)
    assert r.shaping_penalty(float("inf"), float("inf"), False, ttc_s=3.5) == 0.0


def test_forced_braking_cost_charges_the_worst_excess_once():
    # fast_approach sample 3: a car much faster comes from behind in the left lane; moving in front
    # of it at t = 2 s makes it brake at SUMO's emergency 9 m/s2, 6 above the 3 m/s2 threshold.
    from highway_sumo.env.highway_env import HighwaySumoEnv
    from highway_sumo.env.scenarios import load_scenario, sample, scenario_config
    concrete = sample(load_scenario("fast_approach"), 3)
    shaping, measured = [], {}
    for weight, full in ((2.0, False), (0.0, True)):
        env = HighwaySumoEnv(scenario_config(EnvConfig(), concrete, **{"reward.forced_braking_weight": weight}),
                             measure_safety=full)
        env.reset(seed=concrete.seed)
        for t in range(5):
            _, _, _, _, info = env.step(MetaAction.LANE_LEFT if t == 2 else MetaAction.IDLE)
            if weight:
                shaping.append(info["shaping"])
                assert "safety" not in info  # the cost's own measure stays out of info
        measured[full] = env.sim.safety.record.forced_braking_mps2
        env.close()
    assert measured[True] > 3.0 and measured[False] == pytest.approx(measured[True])  # as the scenarios judge it
    assert shaping[:2] == [0.0, 0.0] and shaping[3:] == [0.0, 0.0]
    assert shaping[2] == pytest.approx(2.0 * (measured[True] - 3.0))


def test_the_reward_object_keeps_its_episode_state_and_returns_its_parts():
    """Reward.step is all the env asks: the forced-braking term charges only the growth of the episode's
    worst, reset() starts it over, and the parts add up to the reward the agent gets."""
    from highway_sumo.sim.vehicle_table import VehicleTable

    table = VehicleTable(ids=["ego"], x=np.array([100.0]), lateral=np.zeros(1), vx=np.array([30.0]),
                         vy=np.zeros(1), lane=np.zeros(1, int))
    r = Reward(make_config(reward={"forced_braking_weight": 0.5, "forced_braking_threshold_mps2": 2.0}))
    braked = SafetyRecord(forced_braking_mps2=3.0)  # the episode's worst so far, 1 m/s2 over the bar
    first = r.step(False, 30.0, 0, table, False, False, braked, False, 10)
    assert first.shaping == pytest.approx(0.5 * 1.0)
    assert first.reward == pytest.approx(first.normalised - first.shaping)
    assert r.step(False, 30.0, 0, table, False, False, braked, False, 9).shaping == 0.0  # no new worst
    r.reset()
    assert r.step(False, 30.0, 0, table, False, False, braked, False, 10).shaping == pytest.approx(0.5)
    arrived = r.step(False, 30.0, 0, table, False, False, braked, True, 4)
    assert arrived.arrival_bonus == pytest.approx(4 * arrived.normalised)
    assert arrived.reward == pytest.approx(5 * arrived.normalised)


def test_the_rear_braking_term_charges_the_growth_of_the_braking_asked_behind(make_env):
    """Off by default (the paper's reward, no safety measures read); on, it charges the excess of the episode's
    worst rear braking once, and an env measures it at every step, as the judge does."""
    from highway_sumo.sim.vehicle_table import VehicleTable

    assert make_env().unwrapped.sim.safety is None
    table = VehicleTable(ids=["ego"], x=np.array([100.0]), lateral=np.zeros(1), vx=np.array([30.0]),
                         vy=np.zeros(1), lane=np.zeros(1, int))
    r = Reward(make_config(reward={"rear_braking_weight": 0.5}))

    def shaping(rear_braking_mps2: float) -> float:
        return r.step(False, 30.0, 0, table, False, False, SafetyRecord(rear_braking_mps2=rear_braking_mps2), False,
                      10).shaping

    assert shaping(2.0) == 0.0  # under the bar
    assert shaping(4.0) == pytest.approx(0.5)  # 1 m/s2 over it
    assert shaping(4.0) == 0.0  # no new worst
    env = make_env(reward={"rear_braking_weight": 0.5}).unwrapped
    assert env.sim.safety is not None and not env.sim.safety.forced_braking_only
    env.reset(seed=0)
    _, _, _, _, info = env.step(MetaAction.IDLE)
    assert "safety" in info and info["shaping"] >= 0.0


def test_the_traffic_speed_term_pays_for_the_whole_traffic_speed():
    """reward.traffic_speed_weight: the same ego speed earns more on a road whose other cars move."""
    from highway_sumo.sim.vehicle_table import VehicleTable

    config = make_config(reward={"traffic_speed_weight": 2.0})
    reward = Reward(config)

    def table(others_speed: float) -> VehicleTable:
        return VehicleTable(ids=["ego", "a", "b"], x=np.array([0.0, 50.0, 100.0]), lateral=np.zeros(3),
                            vx=np.array([20.0, others_speed, others_speed]), vy=np.zeros(3),
                            lane=np.zeros(3, dtype=np.int64))

    def step(others_speed: float):
        return reward.step(False, 20.0, 0, table(others_speed), False, False, None, False, 10)

    moving, stopped = step(30.0), step(0.0)
    assert moving.shaping == pytest.approx(2.0 * (1 - (20.0 + 60.0) / 3 / 40.0))
    assert stopped.shaping == pytest.approx(2.0 * (1 - 20.0 / 3 / 40.0))
    assert moving.reward > stopped.reward and moving.normalised == stopped.normalised  # eq. (27) alone unchanged


def test_the_stranding_cost_is_taken_once_where_the_ego_is_stranded():
    """reward.stranded_cost: the step that strands the ego at a lane's end costs it; eq. (27) stays as it was."""
    from highway_sumo.sim.vehicle_table import VehicleTable

    reward = Reward(make_config(reward={"stranded_cost": 3.0}))
    table = VehicleTable(ids=["ego"], x=np.zeros(1), lateral=np.zeros(1), vx=np.array([20.0]), vy=np.zeros(1),
                         lane=np.zeros(1, dtype=np.int64))
    stranded = reward.step(False, 20.0, 0, table, False, False, None, False, 10, stranded=True)
    driving = reward.step(False, 20.0, 0, table, False, False, None, False, 10, stranded=False)
    assert stranded.shaping == pytest.approx(3.0) and driving.shaping == 0.0
    assert stranded.reward == pytest.approx(driving.reward - 3.0) and stranded.normalised == driving.normalised
