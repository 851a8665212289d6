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


def test_evaluate_drives_the_share_with_the_policy_and_says_so(tmp_path):
    """`evaluate --config merge --set traffic.controlled_share=0.25 --policy P`: P drives the share's cars too
    (here crawl: down the grid to its floor), the ego as ever, and the tables count the cars."""
    import json

    import pandas as pd

    from highway_sumo.evaluation.evaluate import evaluate
    from highway_sumo.sim.fcd import read_fcd

    overrides = {"traffic.warmup_s": 30.0, "simulation.episode_s": 12.0, "traffic.controlled_share": 0.25}
    summary, out = evaluate("crawl", episodes=1, env_config="merge", env_overrides=overrides,
                            out_dir=tmp_path / "crawl", fcd_dir=tmp_path / "fcd")
    episodes = pd.read_csv(out / "episodes.csv")
    assert episodes["controlled_cars"].iloc[0] > 0
    assert "controlled_cars" in set(summary["metric"])
    assert json.loads((out / "evaluation.json").read_text())["controlled_share"] == 0.25
    fcd = read_fcd(tmp_path / "fcd" / "fcd_1000000000.xml")
    last = fcd[fcd["time"] == fcd["time"].max()]
    main = last[last["id"].str.startswith("flow0.")]
    index = main["id"].str.split(".").str[1].astype(int)
    controlled = (np.floor((index + 1) * 0.25) > np.floor(index * 0.25)).to_numpy()
    early = fcd[np.isclose(fcd["time"], fcd["time"].max() - 11.0)]  # the FCD's first 30 s are the warm-up
    seen_long = main["id"].isin(early["id"]).to_numpy()  # on the road (and driven) from the episode's start
    assert main["speed"][controlled & seen_long].max() < 11.0  # crawl took them to the grid's floor, 10 m/s
    assert main["speed"][~controlled].mean() > 12.0  # the humans drive on
    # a policy that drives the ego through the simulation cannot drive the share's cars
    with pytest.raises(ConfigError, match="--policy reference drives the ego through the simulation"):
        evaluate("reference", episodes=1, env_config="merge", env_overrides=overrides, out_dir=tmp_path / "ref")
