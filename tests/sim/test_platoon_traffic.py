"""The platoon traffic source (sim/platoon_traffic.py): a source added in one file, found by traffic.source."""

import typing

import numpy as np
import pytest

from highway_sumo.config import TrafficConfig, load_config
from highway_sumo.env.actions import MetaAction
from highway_sumo.env.highway_env import HighwaySumoEnv
from highway_sumo.sim.sumo_files import EGO_ID
from highway_sumo.sim.traffic_source import traffic_sources


def test_every_traffic_source_name_has_its_class():
    names = typing.get_args(TrafficConfig.model_fields["source"].annotation)
    assert sorted(traffic_sources()) == sorted(names)


@pytest.fixture
def platoon_env():
    env = HighwaySumoEnv(load_config("platoon", simulation={"episode_s": 20.0}))
    yield env
    env.close()


def test_the_platoon_starts_in_the_ego_lane_ahead_of_it_at_one_speed(platoon_env):
    platoon_env.reset(seed=3)
    sim = platoon_env.sim
    plan = sim.traffic_plan
    assert [c.id for c in plan] == [f"car{k}" for k in range(6)]
    assert {c.lane for c in plan} == {sim.ego_lane()}
    assert len({c.speed for c in plan}) == 1 and 15.0 <= plan[0].speed <= 18.0
    positions = [c.position for c in plan]
    gaps = np.diff([sim.ego_start] + positions) - sim.config.vehicle.length_m
    assert 30.0 <= gaps[0] <= 60.0 and all(15.0 <= g <= 25.0 for g in gaps[1:])


def test_the_platoon_keeps_its_lane_and_speed_and_blocks_an_idle_ego():
    # with the ego's ACC, so that idling behind the platoon follows it (the paper's ego, with none, runs into it)
    env = HighwaySumoEnv(load_config("platoon", ego={"longitudinal_safety": "idm"}, simulation={"episode_s": 20.0}))
    try:
        env.reset(seed=4)
        sim = env.sim
        speed = sim.traffic_plan[0].speed
        for _ in range(15):
            *_, terminated, truncated, _ = env.step(MetaAction.IDLE)
            assert not (terminated or truncated)
        table = sim.vehicle_table()
    finally:
        env.close()
    platoon = [k for k, vid in enumerate(table.ids) if vid != EGO_ID]
    assert set(table.lane[platoon]) == {table.lane[0]}  # nobody changed lanes
    leader = platoon[int(np.argmax(table.x[platoon]))]
    assert table.vx[leader] == pytest.approx(speed, abs=0.1)  # the leader holds its start speed, its v0
    assert max(table.vx[platoon]) <= speed + 0.1  # the others follow it by IDM
    assert table.vx[0] <= speed + 1.0  # the idle ego, stuck behind it, follows too


def test_the_reference_driver_passes_the_platoon():
    env = HighwaySumoEnv(load_config("platoon", ego={"driver": "reference"}, simulation={"episode_s": 60.0}))
    try:
        env.reset(seed=5)
        done = False
        while not done:
            *_, terminated, truncated, _ = env.step(MetaAction.IDLE)
            done = terminated or truncated
        table = env.sim.vehicle_table()
        assert table.x[0] > max(table.x[1:])  # ahead of the platoon's leader
    finally:
        env.close()
