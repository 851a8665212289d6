"""Mixed autonomy on the merge (traffic.controlled_share, env/controlled_share.py), in real SUMO."""

import math

import numpy as np
import pytest

from highway_sumo.env.actions import MetaAction
from highway_sumo.env.controlled_share import ControlledShare
from highway_sumo.errors import ConfigError

SHORT = {"traffic.warmup_s": 30.0, "simulation.episode_s": 12.0, "ego.driver": "reference"}


def test_the_share_of_the_main_road_cars_is_driven_by_its_meta_actions(make_env):
    env = make_env("merge", **SHORT, **{"traffic.controlled_share": 0.25})
    share = ControlledShare(env)
    env.reset(seed=5)
    share.reset()
    seen = share.observe()
    assert seen, "the warm-up put controlled cars on the road"
    for vid in seen:  # every fourth car of the main road's flow (flow0), none of the ramp's (flow1)
        flow, index = vid.split(".")
        assert flow == "flow0" and math.floor((int(index) + 1) * 0.25) > math.floor(int(index) * 0.25)
    ids = env.sim.vehicle_table().ids
    main = [v for v in ids if v.startswith("flow0.")]
    assert 0.15 < len(seen) / len(main) < 0.35
    table = env.sim.vehicle_table()
    for vid, (obs, info) in seen.items():  # its own view: row 0 is the car itself, its speed its own
        own = env.sim.vehicle_table(seen_from=vid)
        assert own.ids[0] == vid and sorted(own.ids) == sorted(table.ids)
        assert env.observation_space.contains(obs)
        assert obs[0, 3] == pytest.approx(own.vx[0] / env.config.ego.max_speed_mps)  # the vx feature
        mask = info["action_mask"]
        assert not mask[MetaAction.LANE_LEFT] and not mask[MetaAction.LANE_RIGHT]  # longitudinal only
    for _ in range(8):  # down the grid to its floor (10 m/s): SUMO's speed command, under its own checks
        share.apply({vid: MetaAction.SLOWER for vid in share.observe()})
        env.step(MetaAction.IDLE)
    vehicle = env.sim.traci.vehicle
    on_road = [v for v in share.observe() if v in seen]
    assert on_road and all(share.upper[v].target_speed == 10.0 for v in on_road)
    assert np.mean([vehicle.getSpeed(v) for v in on_road]) < 11.0
    humans = [v for v in vehicle.getIDList() if v.startswith("flow0.") and not share.is_controlled(v)]
    assert np.mean([vehicle.getSpeed(v) for v in humans]) > 12.0  # the others drive on as SUMO's IDM


def test_a_share_needs_a_network_and_a_flow_on_the_ego_route(make_env):
    with pytest.raises(ConfigError, match="controlled_share belongs to source flows"):
        make_env(None, **{"traffic.controlled_share": 0.1})
    human = make_env("merge", **SHORT)
    with pytest.raises(ConfigError, match="traffic.controlled_share > 0"):
        ControlledShare(human)
    human.close()  # libsumo: one simulation in a process at a time
    env = make_env("merge", **SHORT, **{"traffic.controlled_share": 0.1,
                                        "traffic.flows": [{"route": ["ramp", "merge", "main_out"],
                                                           "vehicles_per_hour": 400}]})
    with pytest.raises(ConfigError, match="no flow of traffic.flows drives the ego's route"):
        ControlledShare(env)


def test_a_policy_sees_the_merge_with_its_own_observation_and_grid(make_env):
    from highway_sumo.config import load_config

    trained_in = load_config(None, **{"observation.vehicles": 3, "ego.target_speeds_mps": [12.0, 18.0, 24.0]})
    env = make_env("merge", **SHORT, **{"traffic.controlled_share": 0.25})
    share = ControlledShare(env, trained_in)
    assert share.view.road.network == "merge" and share.view.road.length_m == env.config.road.length_m
    env.reset(seed=2)
    share.reset()
    seen = share.observe()
    assert seen and all(obs.shape == (4, 5) for obs, _ in seen.values())  # its 3 vehicles and itself
    assert {info["target_speed"] for _, info in seen.values()} <= {12.0, 18.0, 24.0}
