"""The ring road's FCD, replayed: its picture, its traffic measures, and the verdict on damping the waves,
which a driver that stops the ring must fail."""

import pytest

from highway_sumo.agents.reference import fixed_policy
from highway_sumo.analysis.replay import replay
from highway_sumo.analysis.ring_waves import damps_waves
from highway_sumo.config import load_config
from highway_sumo.rollout.episode import drive
from highway_sumo.sim.fcd import read_fcd

WARMUP_S = 300.0
SEED = 1_000_000_000


def ring_fcd(tmp_path, policy: str, **sections):
    config = load_config("ring", traffic={"warmup_s": WARMUP_S}, simulation={"episode_s": 120.0}, **sections)
    act, overrides = fixed_policy(policy, 0)
    fcd = tmp_path / f"{policy}.xml"
    [(summary, _)] = list(drive(config, act, [SEED], fcd, overrides))
    assert not summary["collision"]
    return fcd


@pytest.fixture(scope="module")
def measured(tmp_path_factory):
    """The ring measures of one seed, from the last minute of each driver's two minutes at the wheel."""
    tmp = tmp_path_factory.mktemp("ring")
    out = {}
    for policy, sections in [("human", {}), ("follower_stopper", {"follower_stopper": {"desired_speed_mps": 4.0}}),
                             ("crawl", {})]:  # SLOWER every second: on the ring's grid, down to a standstill
        metrics, folder = replay(ring_fcd(tmp, policy, **sections), tmp / f"replay_{policy}", animate=False,
                                 from_s=WARMUP_S + 60.0)
        out[policy] = (metrics, folder)
    return out


def test_a_ring_replay_draws_the_ring_and_measures_its_traffic(measured):
    metrics, folder = measured["human"]
    assert (folder / "ring.png").stat().st_size > 0 and (folder / "space_time.png").stat().st_size > 0
    ring = metrics["ring"]
    assert ring["cars"] == 22 and ring["ring_length_m"] == pytest.approx(260.0, abs=1e-3)
    assert ring["measured_s"] == pytest.approx(60.0, abs=0.2)
    assert ring["stop_and_go"] > 2.0  # the humans' waves
    assert ring["flow_veh_per_h"] == pytest.approx(22 / 260 * ring["mean_speed"] * 3600)
    assert not metrics["collision"]
    # the ego's distance comes out as driven, laps and all, not as a position that jumps back each lap
    assert metrics["distance"] > 260.0


def test_the_ring_replay_centres_every_car_on_the_ego(measured):
    from highway_sumo.analysis.replay import on_road

    fcd_path = next(measured["human"][1].parent.glob("human.xml"))
    fcd, _ = on_road(read_fcd(fcd_path), fcd_path)
    ego = fcd[fcd["id"] == "ego"].sort_values("time")
    assert (ego["pos"].diff().dropna() >= -1e-6).all()
    centred = fcd.merge(ego[["time", "pos"]], on="time", suffixes=("", "_ego"))
    assert ((centred["pos"] - centred["pos_ego"]).abs() <= 130.0 + 1e-6).all()


def test_follower_stopper_damps_the_waves_and_a_driver_that_stops_the_ring_does_not(measured):
    human = measured["human"][0]["ring"]
    damped = measured["follower_stopper"][0]["ring"]
    stopped = measured["crawl"][0]["ring"]
    assert damps_waves(damped, human)
    assert stopped["flow_veh_per_h"] < 0.5 * human["flow_veh_per_h"]  # the negative control: it stops everyone
    assert not damps_waves(stopped, human)
    assert not damps_waves(human, human)


def test_fuel_per_km_comes_from_sumos_emissions_device_without_changing_the_traffic(tmp_path):
    short = {"traffic": {"warmup_s": 10.0}, "simulation": {"episode_s": 10.0}}
    act, overrides = fixed_policy("human", 0)
    fcds = {}
    for emissions in (False, True):
        config = load_config("ring", sumo={"fcd_emissions": emissions}, **short)
        fcds[emissions] = tmp_path / f"ring_{emissions}.xml"
        list(drive(config, act, [SEED], fcds[emissions], overrides))
    plain, measured = read_fcd(fcds[False]), read_fcd(fcds[True])
    # the device measures; it does not move a car
    assert plain.equals(measured[plain.columns]) and {"fuel", "CO2"} <= set(measured.columns)
    with_fuel = replay(fcds[True], tmp_path / "r1", animate=False, from_s=5.0)[0]["ring"]
    without = replay(fcds[False], tmp_path / "r2", animate=False, from_s=5.0)[0]["ring"]
    assert 20.0 < with_fuel["fuel_g_per_km"] < 500.0 and with_fuel["co2_g_per_km"] > with_fuel["fuel_g_per_km"]
    assert without["fuel_g_per_km"] != without["fuel_g_per_km"]  # NaN: the FCD has no fuel to sum
