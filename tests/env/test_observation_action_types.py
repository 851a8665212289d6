"""highway-env's OccupancyGrid and TimeToCollision observations and its continuous and discrete
actions, against hand-built situations; and env.unwrapped.configure(dict)."""

import numpy as np
import pytest

from highway_sumo.config import make_config
from highway_sumo.env.acceleration_actions import AccelerationActions
from highway_sumo.env.actions import MetaAction
from highway_sumo.env.grid_observations import OccupancyGridObserver, TimeToCollisionObserver
from highway_sumo.errors import ConfigError
from highway_sumo.sim.vehicle_table import VehicleTable


def table(rows):
    """rows: (x, lane, speed) per vehicle, the ego first; lateral positions at the lane centres (4 m)."""
    x, lane, v = (np.array(col, dtype=float) for col in zip(*rows))
    return VehicleTable(ids=["ego"] + [f"c{k}" for k in range(1, len(rows))], x=x, lateral=lane * 4.0, vx=v,
                        vy=np.zeros(len(rows)), lane=lane.astype(int))


def test_occupancy_grid_has_highway_env_shape_and_cells():
    grid = OccupancyGridObserver(make_config(observation={"type": "occupancy_grid"}))
    assert grid.shape == (4, 11, 11)  # presence, vx, vy, on_road on 5 m cells over +-27.5 m
    # ego in the middle lane at 100 m, 25 m/s; a car 12 m ahead in the right lane at 20 m/s; one 40 m
    # ahead (outside the grid)
    obs = grid.observe(table([(100, 1, 25), (112, 0, 20), (140, 1, 25)]), 0.0)
    presence, vx, _, on_road = obs
    assert presence[5, 5] == 1.0 and vx[5, 5] == 0.0  # the ego at the centre
    assert presence[7, 6] == 1.0 and vx[7, 6] == pytest.approx(-5 / 80)  # 12 m ahead, 4 m to the right
    assert presence.sum() == 2.0  # the car 40 m ahead is off the grid
    assert (on_road[:, [4, 5, 6]] == 1).all() and on_road.sum() == 33  # three lane centres, every column


def test_occupancy_grid_on_road_ends_with_the_road():
    grid = OccupancyGridObserver(make_config(observation={"type": "occupancy_grid"}))
    on_road = grid.observe(table([(10, 0, 20)]), 0.0)[3]  # 10 m along: the grid starts 17.5 m behind the road
    assert (on_road[:3] == 0).all() and (on_road[3:, [3, 4, 5]] == 1).all()  # columns 3.. reach x > 0
    assert (on_road[:, [6, 7]] == 0).all()  # nothing to the right of the rightmost lane


def test_time_to_collision_grid_against_a_hand_computed_case():
    ttc = TimeToCollisionObserver(make_config(observation={"type": "time_to_collision"}))
    assert ttc.shape == (3, 3, 10)
    # ego in the middle lane; a car 30 m ahead (fronts) in the same lane at 15 m/s. Speed index 3 (25 m/s):
    # rows for 20, 25 and 30 m/s; columns left, own, right lane.
    obs = ttc.observe(table([(100, 1, 25), (130, 1, 15)]), 0.0, speed_index=3)
    own = obs[:, 1]
    assert own[1, 3] == 1.0 and own[1, 2] == 0.5 and own[1, 4] == 0.5  # 25 m/s: meets at 3 s, 2.5 s and 3.5 s
    assert own[0, 6] == 1.0 and own[0, 5] == 0.5 and own[0, 7] == 0.5  # 20 m/s: 6 s
    assert obs[:, [0, 2]].sum() == 0.0  # nobody in the side lanes
    right_lane_ego = ttc.observe(table([(100, 0, 25)]), 0.0, speed_index=0)
    assert (right_lane_ego[:, 2] == 1.0).all()  # right of the rightmost lane: off the road counts as a collision
    assert (right_lane_ego[0] == right_lane_ego[1]).all()  # below the lowest speed: the grid's end repeated


def test_acceleration_actions_decode_as_highway_env():
    cont = AccelerationActions(make_config(action={"type": "continuous", "lateral": True}))
    assert cont.space.shape == (2,)
    assert cont.decode([-1.0, 0.0]).acceleration == -5.0 and cont.decode([1.0, 0.0]).acceleration == 5.0
    assert cont.decode([0.0, 0.5]).lane_action == MetaAction.LANE_LEFT
    assert cont.decode([0.0, -0.5]).lane_action == MetaAction.LANE_RIGHT
    assert cont.decode([0.0, 0.2]).lane_action == MetaAction.IDLE
    assert cont.decode([3.0, 0.0]).acceleration == 5.0  # clipped to [-1, 1] first
    with pytest.raises(ValueError, match="not finite"):
        cont.decode([np.nan, 0.0])
    disc = AccelerationActions(make_config(action={"type": "discrete", "actions_per_axis": 5}))
    assert disc.space.n == 5 and [disc.decode(k).acceleration for k in range(5)] == [-5.0, -2.5, 0.0, 2.5, 5.0]
    with pytest.raises(ValueError, match="0..4"):
        disc.decode(5)


def test_continuous_actions_drive_the_ego(make_env):
    env = make_env(traffic={"vehicles": 0}, action={"type": "continuous", "lateral": True},
                   ego={"initial_speed_mps": [24.0, 24.0]})
    env.reset(seed=0)
    _, _, _, _, braking = env.step(np.array([-1.0, 0.0], dtype=np.float32))
    assert braking["speed"] == pytest.approx(24.0 - 5.0, abs=0.3) and braking["action"] == MetaAction.SLOWER
    _, _, _, _, left = env.step(np.array([0.0, 1.0], dtype=np.float32))
    assert left["action"] == MetaAction.LANE_LEFT and left["target_lane"] == 2
    assert left["speed"] == pytest.approx(braking["speed"], abs=0.1)  # 0 asks for no acceleration


def test_configure_changes_the_spaces_and_validates(make_env):
    env = make_env()
    env.unwrapped.configure({"observation": {"type": "occupancy_grid"}, "action.type": "discrete"})
    obs, _ = env.reset(seed=0)
    assert obs.shape == (4, 11, 11) and env.action_space.n == 3
    with pytest.raises(ConfigError, match="lanes_count"):
        env.configure({"lanes_count": 4})  # highway-env's key is not ours: named, not ignored
    with pytest.raises(ConfigError, match="grid_step_m"):
        env.configure({"observation.grid_step_m": [0.0, 5.0]})


def test_the_dqn_trainer_names_the_types_it_cannot_learn_from():
    from highway_sumo.agents.torchrl_env import env_spaces
    with pytest.raises(ConfigError, match="kinematics observations and meta-actions"):
        env_spaces(make_config(observation={"type": "occupancy_grid"}))
