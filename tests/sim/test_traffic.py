"""Where the surrounding cars start: highway-env's placement (the paper default) and the per-lane one."""

import math

import numpy as np
import pytest

from highway_sumo.config import make_config
from highway_sumo.sim.idm import Idm
from highway_sumo.sim.traffic_plan import EgoStart, plan_traffic

EGO = EgoStart(lane=1, position=55.0, speed=24.0)


def _same_lane_pairs(cars, ego=EGO):
    """(follower, leader) pairs of consecutive vehicles in one lane, the ego as the first follower."""
    last = {ego.lane: ("ego", ego.position, ego.speed)}
    pairs = []
    for car in cars:
        if car.lane in last:
            pairs.append((last[car.lane], car))
        last[car.lane] = (car.id, car.position, car.speed)
    return pairs


def test_highway_env_placement_follows_create_random():
    config = make_config(traffic={"safe_start": False})
    cars = plan_traffic(config, np.random.default_rng(7), EGO)
    assert len(cars) == 30 and len({c.id for c in cars}) == 30
    fronts = [EGO.position] + [c.position for c in cars]
    lane_factor = math.exp(-5 / 40 * 3)
    for prev, car in zip(fronts, cars):
        jitter = (car.position - prev) / ((12 + car.speed) * lane_factor)
        assert 0.9 <= jitter <= 1.1  # one car after another, ahead of the last one placed
        assert 20.0 <= car.speed <= 23.0
    assert {c.lane for c in cars} == {0, 1, 2}
    # one long row of ~24 m offsets, not three walls of cars side by side
    assert 24 * 30 * 0.9 <= cars[-1].position - EGO.position <= 24 * 30 * 1.1


def test_density_divides_the_offsets():
    base = plan_traffic(make_config(traffic={"safe_start": False}), np.random.default_rng(3), EGO)
    dense = plan_traffic(make_config(traffic={"safe_start": False, "density": 2.0}), np.random.default_rng(3), EGO)
    span = lambda cars: cars[-1].position - EGO.position  # noqa: E731
    assert span(dense) == pytest.approx(span(base) / 2)


def test_safe_start_leaves_every_follower_room_to_brake_at_b():
    config = make_config()
    idm, length = Idm(config), config.vehicle.length_m
    moved = 0
    for seed in range(20):
        cars = plan_traffic(config, np.random.default_rng(seed), EGO)
        for (fid, f_front, f_speed), car in _same_lane_pairs(cars):
            desired = config.ego.max_speed_mps if fid == "ego" else f_speed
            gap = car.position - length - f_front
            assert idm.acceleration(f_speed, desired, gap, car.speed) >= -config.idm.b - 1e-9
        raw = plan_traffic(make_config(traffic={"safe_start": False}), np.random.default_rng(seed), EGO)
        moved += sum(a.position != b.position for a, b in zip(cars, raw))
    assert moved > 0  # the rule does act: highway-env's own draws brake harder than b


def test_no_car_brakes_harder_than_b_in_the_first_second(make_env):
    """On 50 held-out seeds, in SUMO, no surrounding car decelerates beyond b = 5 m/s2 (to 1e-3) in
    the first simulated second. (highway-env's own placement brakes at its ACC_MAX in every seed.)"""
    env = make_env()
    v, b = env.sim.traci.vehicle, env.config.idm.b
    worst = 0.0
    for seed in range(1_000_000_000, 1_000_000_050):
        env.reset(seed=seed)
        assert len(v.getIDList()) == 31
        for _ in range(env.config.simulation.steps_per_action):
            env.sim.advance(1)
            worst = min(worst, min(v.getAcceleration(c) for c in v.getIDList() if c != "ego"))
    assert -b - 1e-3 <= worst < 0.0


def test_per_lane_placement_is_kept_as_an_option():
    config = make_config(traffic={"placement": "per_lane", "vehicles_per_lane": 4, "gap_m": [30.0, 30.0]})
    cars = plan_traffic(config, np.random.default_rng(0), EGO)
    assert len(cars) == 12 and [sum(c.lane == k for c in cars) for k in range(3)] == [4, 4, 4]
    lane0 = [c.position for c in cars if c.lane == 0]
    assert np.allclose(np.diff(lane0), 30.0 + config.vehicle.length_m)
