"""SUMO's IDM against eq. (1)-(2) in a constructed two-car scenario."""

import math

import pytest

from highway_sumo.sim.idm import Idm
from highway_sumo.config import EnvConfig


def eq_1_2(v, v0, gap, v_lead, a_max=6.0, b=5.0, T=1.5, d0=5.0, delta=4.0):
    d_tar = d0 + v * T + v * (v - v_lead) / (2 * math.sqrt(a_max * b))
    return a_max * (1 - (v / v0) ** delta - (d_tar / gap) ** 2)


def test_python_idm_is_eq_1_2():
    idm = Idm(EnvConfig())
    assert idm.acceleration(20.0, 25.0, 40.0, 18.0) == pytest.approx(eq_1_2(20.0, 25.0, 40.0, 18.0))
    assert idm.acceleration(20.0, 25.0) == pytest.approx(6.0 * (1 - (20 / 25) ** 4))


def test_sumo_follower_accelerates_as_eq_1_2(make_env):
    # One lane: the ego at the back, then car0_0 (follower) 40 m behind car0_1 (leader), both at
    # 20 m/s wanting 25 m/s. The follower's SUMO acceleration each step must be eq. (1)-(2) of the
    # state before that step.
    env = make_env(road={"lanes": 1}, traffic={
        "placement": "per_lane", "vehicles_per_lane": 2, "initial_speed_mps": [20.0, 20.0], "desired_speed_mps": [25.0, 25.0],
        "first_gap_m": [300.0, 300.0], "gap_m": [40.0, 40.0]})
    env.reset(seed=0)
    v, length = env.sim.traci.vehicle, env.config.vehicle.length_m
    checked = 0
    for _ in range(40):
        f_speed, l_speed = v.getSpeed("car0_0"), v.getSpeed("car0_1")
        gap = v.getLanePosition("car0_1") - length - v.getLanePosition("car0_0")
        expected = eq_1_2(f_speed, 25.0, gap, l_speed)
        env.sim.advance(1)
        assert v.getAcceleration("car0_0") == pytest.approx(expected, abs=1e-6)
        checked += 1
    assert checked == 40 and v.getAcceleration("car0_0") != pytest.approx(v.getAcceleration("car0_1"))
