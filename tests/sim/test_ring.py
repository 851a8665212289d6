"""The ring road (configs/env/ring.yaml) in real SUMO: a closed lane, the humans' waves, FollowerStopper."""

import numpy as np
import pytest
import sumolib

from highway_sumo.config import load_config
from highway_sumo.errors import ConfigError
from highway_sumo.sim.ego_driver import FollowerStopperDriver
from highway_sumo.sim.ego import EgoLowLevel
from highway_sumo.sim.road.ring import RING_EDGES
from highway_sumo.sim.simulation import HighwaySimulation
from highway_sumo.sim.sumo_files import EGO_ID


def ring(driver="human", warmup_s=300.0, noise=0.2, episode_s=120.0, **sections):
    return load_config("ring", ego={"driver": driver}, traffic={"warmup_s": warmup_s, "accel_noise_mps2": noise},
                       simulation={"episode_s": episode_s}, **sections)


def speeds_over(config, seed: int, seconds: float) -> np.ndarray:
    """Every car's speed once a second after the warm-up (rows: seconds; columns: cars)."""
    sim = HighwaySimulation(config)
    try:
        sim.reset(np.random.default_rng(seed))
        rows = []
        for _ in range(round(seconds)):
            out = sim.advance(round(1.0 / config.simulation.step_s))
            assert out.collision is None
            rows.append(sim.vehicle_table().vx)
        return np.array(rows)
    finally:
        sim.close()


def stop_and_go(speeds: np.ndarray) -> float:
    return float(speeds.std(axis=0).mean())


def test_the_ring_closes_on_itself_and_positions_centre_on_the_ego():
    config = ring(warmup_s=0.0, noise=0.0)
    sim = HighwaySimulation(config)
    try:
        net = sumolib.net.readNet(str(sim.files.net))
        assert sum(net.getEdge(e).getLength() for e in RING_EDGES) == pytest.approx(260.0, abs=1e-3)
        sim.reset(np.random.default_rng(0))
        assert len(sim.traci.vehicle.getIDList()) == 22
        last = sim.ego_position()
        for _ in range(120):  # two minutes at ~4.8 m/s: more than two laps
            sim.advance(10)
            table = sim.vehicle_table()
            assert table.x[0] >= last  # the ego's position grows without end
            last = float(table.x[0])
            assert np.all(np.abs(table.x[1:] - table.x[0]) <= 130.0 + 1e-6)  # everyone within half a ring
            ahead = table.x[1:] - table.x[0]
            gaps = np.sort(ahead[ahead > 0])
            assert gaps[0] == pytest.approx(260.0 / 22, abs=0.5)  # the car just ahead round the ring, not across
        assert sim.ego_distance() > 2 * 260.0
        assert sim.traci.vehicle.getDistance(EGO_ID) == pytest.approx(sim.ego_distance(), abs=1e-6)
    finally:
        sim.close()


def test_noise_sets_off_waves_that_a_noiseless_ring_never_makes():
    waves = stop_and_go(speeds_over(ring(noise=0.2), seed=0, seconds=60))
    uniform = stop_and_go(speeds_over(ring(noise=0.0), seed=0, seconds=60))
    assert waves > 2.0  # stop and go: the cars swing between a standstill and twice the mean speed
    assert uniform < 0.01


def test_follower_stopper_damps_the_waves_the_humans_make():
    human = speeds_over(ring("human"), seed=1, seconds=120)
    damped = speeds_over(ring("follower_stopper", follower_stopper={"desired_speed_mps": 4.0}), seed=1, seconds=120)
    assert stop_and_go(damped[60:]) < 0.5 * stop_and_go(human[60:])
    assert damped[60:].mean() > human[60:].mean()  # and the ring flows faster, not slower


def test_a_ring_without_noise_drives_ego_and_traffic_alike():
    """The human ego is one more ring car: on a noiseless ring from a uniform start all stay at one speed."""
    speeds = speeds_over(ring("human", noise=0.0, warmup_s=100.0), seed=0, seconds=10)
    assert np.ptp(speeds[-1]) < 1e-6


def test_follower_stopper_command_follows_stern_et_al():
    config = ring("follower_stopper")
    driver = FollowerStopperDriver(config, EgoLowLevel(config))
    u = config.follower_stopper.desired_speed_mps
    assert driver.command(gap=50.0, speed=4.0, leader_speed=4.0) == u  # room enough: U
    assert driver.command(gap=4.0, speed=4.0, leader_speed=4.0) == 0.0  # closer than dx1: stop
    assert driver.command(gap=5.25, speed=3.0, leader_speed=3.0) == pytest.approx(3.0)  # at dx2: the leader's speed
    assert driver.command(gap=5.25, speed=3.0, leader_speed=9.0) == pytest.approx(u)  # never above U
    # closing in widens the gaps: at 6 m, closing at 2 m/s, it commands less than without closing
    assert driver.command(6.0, 5.0, 3.0) < driver.command(6.0, 3.0, 3.0)


@pytest.mark.parametrize("sections, named", [
    ({"road": {"lanes": 3}}, "lanes"),
    ({"traffic": {"source": "idm_mobil", "accel_noise_mps2": 0.0}}, "traffic.source ring"),
    ({"road": {"destination_m": 100.0}}, "destination"),
    ({"traffic": {"vehicles": 60}}, "traffic.vehicles 60 and the ego do not fit"),
])
def test_a_ring_that_cannot_be_is_refused_by_name(sections, named):
    with pytest.raises(ConfigError, match=named):
        load_config("ring", **sections)


def test_ring_drivers_and_noise_belong_to_the_ring():
    with pytest.raises(ConfigError, match="ego.driver human"):
        load_config(None, ego={"driver": "human"})
    with pytest.raises(ConfigError, match="follower_stopper"):
        load_config(None, ego={"driver": "follower_stopper"})
    with pytest.raises(ConfigError, match="accel_noise_mps2"):
        load_config(None, traffic={"accel_noise_mps2": 0.2})
