"""Several learned cars on the ring road: highway_sumo.parallel_env against PettingZoo's API test and the
single-agent env, in real SUMO."""

import numpy as np
import pytest
from pettingzoo.test import parallel_api_test

import highway_sumo
from highway_sumo.env.actions import MetaAction
from highway_sumo.env.highway_env import HighwaySumoEnv
from highway_sumo.env.metrics import EPISODE_METRICS
from highway_sumo.errors import ConfigError

SHORT = {"traffic": {"warmup_s": 60.0}, "simulation": {"episode_s": 20.0}}


@pytest.fixture
def make_parallel():
    made = []

    def _make(controlled_vehicles=3, **config):
        env = highway_sumo.parallel_env(controlled_vehicles, **{**SHORT, **config})
        made.append(env)
        return env

    yield _make
    for env in made:
        env.close()


def test_pettingzoo_parallel_api_test_passes(make_parallel):
    env = make_parallel(3)
    assert env.possible_agents == ["ego", "car6", "car14"]  # spread evenly round the ring of 22
    with pytest.warns(UserWarning, match="options"):
        parallel_api_test(env, num_cycles=25)


def test_every_agent_has_its_own_targets_rewards_and_masks(make_parallel):
    env = make_parallel(3)
    obs, infos = env.reset(seed=3)
    assert set(obs) == set(env.possible_agents) and all(env.observation_space(a).contains(o) for a, o in obs.items())
    for _ in range(8):  # car6 down to a standstill, car14 up to the top of the grid, the ego holds
        obs, rewards, terminated, truncated, infos = env.step(
            {"ego": MetaAction.IDLE, "car6": MetaAction.SLOWER, "car14": MetaAction.FASTER})
    assert infos["car6"]["target_speed"] == 0.0 and infos["car14"]["target_speed"] == 8.0
    assert not infos["car6"]["action_mask"][MetaAction.SLOWER] and not infos["car14"]["action_mask"][MetaAction.FASTER]
    assert infos["car6"]["speed"] < 0.5
    assert rewards["car6"] < rewards["ego"]  # its own speed: the paper's reward, each agent's own
    assert all(env.observation_space(a).contains(o) for a, o in obs.items())


def test_every_agent_info_holds_the_episode_metric_table(make_parallel):
    env = make_parallel(3)
    _, infos = env.reset(seed=2)
    keys = {m.info for m in EPISODE_METRICS if m.info is not None}
    assert all(keys <= set(info) for info in infos.values())
    for _ in range(5):
        _, _, _, _, infos = env.step({a: MetaAction.IDLE for a in env.agents})
    assert all(keys <= set(info) for info in infos.values())
    for vid in ("car6", "car14"):  # its distance over the time since reset; seeds and collisions as the ego's
        info = infos[vid]
        assert info["mean_speed"] == pytest.approx(info["distance"] / 5.0) and info["seed"] == 2
        assert not info["collision"] and info["collision_partner"] == ""


def test_a_car_that_collides_leaves_and_the_others_go_on(make_parallel):
    # no ACC: car6 at the top of the grid runs into the human car ahead of it
    env = make_parallel(3, ego={"longitudinal_safety": "none"})
    env.reset(seed=0)
    gone = None
    for _ in range(20):
        _, _, terminated, truncated, infos = env.step({a: MetaAction.FASTER if a == "car6" else MetaAction.IDLE
                                                       for a in env.agents})
        if terminated.get("car6"):
            gone = infos["car6"]
            break
    assert gone is not None and gone["collision"]
    assert gone["collision_partner"].startswith("car") and gone["collision_type"] == "collision"  # SUMO's rear-end
    assert env.agents == ["ego", "car14"]
    _, _, terminated, truncated, _ = env.step({a: MetaAction.IDLE for a in env.agents})
    assert set(terminated) == {"ego", "car14"} and not any(terminated.values())


def test_one_agent_is_the_single_agent_env_step_for_step(make_parallel):
    actions = [MetaAction.FASTER, MetaAction.IDLE, MetaAction.SLOWER, MetaAction.SLOWER, MetaAction.IDLE] * 3
    env = make_parallel(1)
    obs, _ = env.reset(seed=11)
    parallel = [obs["ego"]]
    for a in actions:
        obs, rewards, *_ = env.step({"ego": a})
        parallel.append((obs["ego"], rewards["ego"]))
    env.close()
    single = HighwaySumoEnv("ring", **SHORT)
    try:
        obs, _ = single.reset(seed=11)
        assert np.array_equal(obs, parallel[0])
        for a, (p_obs, p_reward) in zip(actions, parallel[1:]):
            obs, reward, *_ = single.step(a)
            assert np.array_equal(obs, p_obs) and reward == p_reward
    finally:
        single.close()


def test_cars_that_hold_a_moderate_speed_damp_the_humans_waves(make_parallel):
    """Mixed autonomy: three agents holding 4 m/s (under their ACC) against the same ring all human."""

    def stop_and_go(env, act):
        obs, infos = env.reset(seed=1_000_000_000)
        speeds = []
        while env.agents:
            obs, _, _, _, infos = env.step({a: act(infos[a]) for a in env.agents})
            speeds.append(env.state()[1])
        return float(np.array(speeds[30:]).std(axis=0).mean()), float(np.mean(speeds[30:]))

    def hold(target):
        return lambda info: (MetaAction.FASTER if info["target_speed"] < target else
                             MetaAction.SLOWER if info["target_speed"] > target else MetaAction.IDLE)

    ring = {"traffic": {"warmup_s": 300.0}, "simulation": {"episode_s": 120.0}}
    human_like = make_parallel(3, ego={"driver": "agent"}, **ring)  # FASTER to the grid's top: IDM behind its leader
    waves, human_speed = stop_and_go(human_like, hold(8.0))
    human_like.close()  # libsumo runs one simulation a process
    damped, damped_speed = stop_and_go(make_parallel(3, **ring), hold(4.0))
    assert damped < 0.5 * waves and damped_speed > human_speed


def test_parallel_env_refuses_what_it_cannot_drive():
    with pytest.raises(ConfigError, match="source ring"):
        highway_sumo.parallel_env(2, config="paper")
    with pytest.raises(ConfigError, match="controlled_vehicles"):
        highway_sumo.parallel_env(0)
    with pytest.raises(ConfigError, match="controlled_vehicles 30 exceeds vehicles 21"):
        highway_sumo.parallel_env(31)
