"""The ego's lower level: speed tracking, finite lane changes, and real collisions."""

import numpy as np
import pytest

from highway_sumo.env.actions import MetaAction

EMPTY_ROAD = {"traffic": {"vehicles": 0}}


def test_faster_and_slower_reach_their_target_speeds(make_env):
    env = make_env(**EMPTY_ROAD, ego={"initial_speed_mps": [25.0, 25.0]})
    env.reset(seed=0)
    for _ in range(3):
        env.step(MetaAction.FASTER)
    for _ in range(4):
        _, _, _, _, info = env.step(MetaAction.IDLE)
    assert info["target_speed"] == 40.0 and info["speed"] == pytest.approx(40.0, abs=0.05)
    for _ in range(4):
        env.step(MetaAction.SLOWER)
    for _ in range(4):
        _, _, _, _, info = env.step(MetaAction.IDLE)
    assert info["target_speed"] == 20.0 and info["speed"] == pytest.approx(20.0, abs=0.05)


def test_acceleration_stays_in_the_control_range(make_env):
    env = make_env(**EMPTY_ROAD, ego={"initial_speed_mps": [25.0, 25.0], "target_speeds_mps": [10.0, 25.0, 40.0]})
    env.reset(seed=0)
    env.sim.set_ego_targets(env.sim.ego_lane(), 40.0)
    result = env.sim.advance(20)
    assert max(result.accelerations) == pytest.approx(5.0)
    v = env.sim.ego_speed()
    assert v == pytest.approx(25.0 + 5.0 * 1.0, abs=1e-6)  # saturated at +5 m/s2 for the whole second


def test_lane_change_takes_its_configured_time_and_ends_centred(make_env):
    env = make_env(**EMPTY_ROAD, simulation={"lane_change_duration_s": 1.5}, ego={"start_lane": 1})
    env.reset(seed=0)
    v, sim = env.sim.traci.vehicle, env.sim
    lane0_y = v.getPosition("ego")[1]
    env.upper.apply(MetaAction.LANE_LEFT, sim.ego_lane(), False)
    sim.set_ego_targets(env.upper.lane, env.upper.target_speed)
    shift = []
    for _ in range(40):
        sim.advance(1)
        shift.append(v.getPosition("ego")[1] - lane0_y)
    shift = np.array(shift)
    width = env.config.road.lane_width_m
    assert np.all(np.diff(shift) >= -1e-9), "moves sideways monotonically, never back"
    assert np.max(np.diff(shift)) < width / 10, "never a jump"
    steps_to_95 = int(np.argmax(shift >= 0.95 * width)) + 1
    assert 1.3 <= steps_to_95 * 0.05 <= 1.55
    assert shift[-1] == pytest.approx(width) and v.getLateralLanePosition("ego") == pytest.approx(0.0)
    assert sim.ego_lane() == 2


def test_lane_actions_during_a_lane_change_are_masked(make_env):
    env = make_env(**EMPTY_ROAD, simulation={"lane_change_duration_s": 1.5}, ego={"start_lane": 0})
    env.reset(seed=0)
    _, _, _, _, info = env.step(MetaAction.LANE_LEFT)
    assert info["action"] == MetaAction.LANE_LEFT
    assert not info["action_mask"][MetaAction.LANE_LEFT] and not info["action_mask"][MetaAction.LANE_RIGHT]
    _, _, _, _, info = env.step(MetaAction.LANE_LEFT)
    assert info["action"] == MetaAction.IDLE  # still changing: acts as IDLE
    _, _, _, _, info = env.step(MetaAction.IDLE)
    assert info["lane"] == 1 and info["action_mask"][MetaAction.LANE_LEFT]


def test_lane_change_off_the_road_is_idle(make_env):
    env = make_env(**EMPTY_ROAD, ego={"start_lane": 2})
    _, info = env.reset(seed=0)
    assert not info["action_mask"][MetaAction.LANE_LEFT]
    _, _, _, _, info = env.step(MetaAction.LANE_LEFT)
    assert info["action"] == MetaAction.IDLE and info["lane"] == 2 and info["lane_changes"] == 0


def _one_car_per_lane(make_env):
    return make_env(traffic={"placement": "per_lane", "vehicles_per_lane": 1, "first_gap_m": [30.0, 30.0], "initial_speed_mps": [20.0, 20.0]},
                    ego={"initial_speed_mps": [25.0, 25.0]})


def test_forced_rear_end_collision_is_detected_and_terminates(make_env):
    env = _one_car_per_lane(make_env)
    env.reset(seed=0)
    for _ in range(20):
        _, reward, terminated, truncated, info = env.step(MetaAction.FASTER)
        if terminated:
            break
    assert terminated and not truncated
    assert info["collision"] and info["collision_type"] == "collision" and info["collision_partner"] == "car1_0"
    assert info["reward_terms"]["collision"] == -1.0


def test_forced_side_collision_is_detected_and_terminates(make_env):
    env = _one_car_per_lane(make_env)
    env.reset(seed=0)
    v = env.sim.traci.vehicle
    v.moveTo("car2_0", "highway_2", v.getLanePosition("ego") + 1.0)  # right beside the ego, on its left
    v.setSpeed("car2_0", 25.0)
    _, _, terminated, _, info = env.step(MetaAction.LANE_LEFT)
    assert terminated and info["collision"] and info["collision_type"] == "side"
    assert info["collision_partner"] == "car2_0"
    assert info["time"] < 1.0  # mid-maneuver, not after it


def test_no_teleports(make_env):
    env = make_env()
    env.reset(seed=3)
    for _ in range(30):
        env.sim.advance(20)
        assert env.sim.traci.simulation.getStartingTeleportNumber() == 0


def test_a_finished_lane_change_frees_the_next_lane_action(make_env):
    # The default 1 s lane change ends with the policy step: the next step may change lane again.
    env = make_env(traffic={"placement": "per_lane", "vehicles_per_lane": 1})
    env.reset(seed=1_000_000_003)
    _, _, _, _, info = env.step(MetaAction.LANE_LEFT)
    assert info["action"] == MetaAction.LANE_LEFT and info["lane"] == 2
    assert env.sim.traci.vehicle.getLateralLanePosition("ego") == pytest.approx(0.0)
    assert info["action_mask"][MetaAction.LANE_RIGHT] and not env.sim.ego_changing_lane()
    _, _, _, _, info = env.step(MetaAction.LANE_RIGHT)
    assert info["action"] == MetaAction.LANE_RIGHT and info["lane"] == 1 and info["lane_changes"] == 1
