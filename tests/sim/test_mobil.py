"""MOBIL, eq. (3)-(4): takes a clearly profitable safe gap, refuses an unsafe one and an unprofitable one."""

import pytest

from highway_sumo.config import EnvConfig, make_config
from highway_sumo.sim.idm import Idm
from highway_sumo.sim.mobil import Mobil
from highway_sumo.sim.snapshot import TrafficSnapshot, VehicleState

CONFIG = EnvConfig()


def snapshot(*cars):
    return TrafficSnapshot([VehicleState(*c) for c in cars], lanes=3, vehicle_length=5.0)


def mobil(config=CONFIG):
    return Mobil(config, Idm(config))


def test_profitable_safe_gap_is_taken():
    # c stuck 10 m behind a slow car in lane 0; lane 1 is empty.
    snap = snapshot(("c", 0, 100.0, 25.0, 30.0), ("slow", 0, 115.0, 15.0, 15.0))
    assert mobil().decide(snap, "c") == 1


def test_unsafe_gap_is_refused():
    # The same, but a fast car is 3 m behind c's position in lane 1: it would brake far beyond b_safe.
    fast_follower = ("n", 1, 92.0, 30.0, 30.0)
    snap = snapshot(("c", 0, 100.0, 25.0, 30.0), ("slow", 0, 115.0, 15.0, 15.0), fast_follower)
    m = mobil()
    assert m.follow_accel(snap, snap.by_id["n"], snap.by_id["c"]) < -CONFIG.mobil.b_safe
    assert m.incentive(snap, "c", 1) is None
    assert m.decide(snap, "c") is None


def test_overlapping_gap_is_refused():
    snap = snapshot(("c", 0, 100.0, 25.0, 30.0), ("slow", 0, 115.0, 15.0, 15.0), ("side", 1, 102.0, 25.0, 25.0))
    assert mobil().incentive(snap, "c", 1) is None


def test_is_safe_is_the_safety_criterion_alone():
    # Unprofitable (lane 1's leader is as slow as lane 0's) but safe: is_safe says yes, decide says stay.
    snap = snapshot(("c", 0, 100.0, 25.0, 30.0), ("slow", 0, 115.0, 15.0, 15.0), ("slow1", 1, 115.0, 15.0, 15.0))
    m = mobil()
    assert m.is_safe(snap, "c", 1) and m.decide(snap, "c") is None
    assert not m.is_safe(snapshot(("c", 0, 100.0, 25.0, 30.0), ("n", 1, 92.0, 30.0, 30.0)), "c", 1)
    assert not m.is_safe(snapshot(("c", 0, 100.0, 25.0, 30.0), ("side", 1, 102.0, 25.0, 25.0)), "c", 1)


def test_unprofitable_change_is_refused():
    # Free road everywhere: nothing to gain.
    snap = snapshot(("c", 1, 100.0, 25.0, 30.0))
    m = mobil()
    assert m.incentive(snap, "c", 0) == pytest.approx(0.0)
    assert m.decide(snap, "c") is None


def test_gain_below_threshold_is_refused():
    # A leader far enough ahead that the gain of leaving exists but stays under a_th.
    snap = snapshot(("c", 0, 100.0, 25.0, 26.0), ("lead", 0, 405.0, 25.0, 25.0))
    m = mobil()
    gain = m.incentive(snap, "c", 1)
    assert 0 < gain < CONFIG.mobil.a_threshold
    assert m.decide(snap, "c") is None
    assert mobil(make_config(mobil={"a_threshold": gain / 2})).decide(snap, "c") == 1


def _two_lane_env(make_env):
    env = make_env(road={"lanes": 2}, traffic={
        "placement": "per_lane", "vehicles_per_lane": 2, "initial_speed_mps": [25.0, 25.0], "first_gap_m": [100.0, 100.0],
        "gap_m": [20.0, 20.0]})
    env.reset(seed=0)
    v = env.sim.traci.vehicle
    for vid in ("car1_0", "car1_1"):
        v.moveTo(vid, "highway_1", 3000.0)
    v.setMaxSpeed("car0_1", 10.0)  # a slow leader in lane 0
    v.setMaxSpeed("car0_0", 30.0)
    env.sim.desired_speed.update({"car0_1": 10.0, "car0_0": 30.0})
    return env, v


def test_sumo_car_overtakes_a_slow_leader(make_env):
    env, v = _two_lane_env(make_env)
    env.sim.advance(60)
    assert v.getLaneIndex("car0_0") == 1 and v.getLateralLanePosition("car0_0") == pytest.approx(0.0)
    assert v.getLaneIndex("car0_1") == 0


def test_sumo_car_waits_while_the_gap_is_occupied(make_env):
    env, v = _two_lane_env(make_env)
    env.sim.advance(1)
    v.moveTo("car1_0", "highway_1", v.getLanePosition("car0_0") - 1.0)  # right beside it
    v.setSpeed("car1_0", v.getSpeed("car0_0"))
    env.sim.advance(19)
    assert v.getLaneIndex("car0_0") == 0
