"""The merge's traffic measures (analysis/merge_flow.py) and their negative control, in real SUMO."""

import pytest

from highway_sumo.analysis.merge_flow import improves_merge, merge_measures
from highway_sumo.env.actions import MetaAction
from highway_sumo.env.controlled_share import ControlledShare
from highway_sumo.env.highway_env import HighwaySumoEnv
from highway_sumo.sim.fcd import read_fcd
from highway_sumo.sim.sumo_files import EGO_ID

SHORT = {"traffic.warmup_s": 40.0, "simulation.episode_s": 40.0, "ego.driver": "reference"}


def episode(tmp_path, label, share=0.0, action=None):
    env = HighwaySumoEnv("merge", fcd_output=str(tmp_path / f"{label}_{{seed}}.xml"),
                         **SHORT, **{"traffic.controlled_share": share})
    controlled = ControlledShare(env) if share else None
    try:
        env.reset(seed=1_000_000_001)
        if controlled:
            controlled.reset()
        done = False
        while not done:
            if controlled:
                controlled.apply({car: action for car in controlled.observe()})
            *_, terminated, truncated, _ = env.step(MetaAction.IDLE)
            done = terminated or truncated
        cars = set(controlled.seen) if controlled else set()
    finally:
        env.close()
    return read_fcd(tmp_path / f"{label}_1000000001.xml"), cars


def test_a_crawling_share_slows_the_merge_and_fails_the_verdict(tmp_path):
    human_fcd, _ = episode(tmp_path, "human")
    human = merge_measures(human_fcd)
    assert human["measured_s"] == pytest.approx(40.0, abs=0.2)  # the ego's episode, not the warm-up
    # every car that entered the road past the merge in the window, each once
    since = human_fcd.loc[human_fcd["id"] == EGO_ID, "time"].min()
    edge = human_fcd["lane"].str.rsplit("_", n=1).str[0]
    entered = human_fcd[edge == "main_out"].groupby("id")["time"].min()
    assert human["outflow_veh_per_h"] == pytest.approx((entered >= since).sum() / 40.0 * 3600, rel=0.03)
    assert human["controlled_cars"] == 0 and improves_merge(human, human)

    crawl_fcd, cars = episode(tmp_path, "crawl", 0.3, MetaAction.SLOWER)
    crawl = merge_measures(crawl_fcd, cars)
    assert crawl["controlled_cars"] >= 5
    assert crawl["mean_speed"] < human["mean_speed"] - 1.0
    assert not improves_merge(crawl, human)
    # the controlled cars' own braking is not counted as braking forced on the humans
    assert crawl["humans_hard_braking_share"] == merge_measures(
        crawl_fcd[~crawl_fcd["id"].isin(cars)], ())["humans_hard_braking_share"]


def test_the_merges_fuel_per_km_is_every_cars_over_its_distance():
    import pandas as pd

    from highway_sumo.sim.fcd import per_km

    samples = pd.DataFrame({"speed": [10.0, 20.0, 0.0], "fuel": [600.0, 900.0, 300.0]})  # mg/s
    assert per_km(samples) == pytest.approx(1800.0 / 30.0)  # mg/s over m/s: mg/m, that is g/km
    assert per_km(samples.drop(columns="fuel")) != per_km(samples.drop(columns="fuel"))  # NaN without fuel
