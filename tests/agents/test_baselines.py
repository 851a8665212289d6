"""The baselines a learner must beat: the tuned reference and the look-ahead planner, on real SUMO."""

import math

import pytest

from highway_sumo.agents.lookahead import LANE_CHANGES, LookaheadSettings, _Outcome, _Planner, choose, load_settings
from highway_sumo.agents.reference import fixed_policy, tuned_reference_overrides
from highway_sumo.config import EnvConfig, make_config
from highway_sumo.env.actions import MetaAction
from highway_sumo.rollout.episode import run_episode
from highway_sumo.env.scenarios import load_scenario, sample, scenario_config
from highway_sumo.errors import ConfigError
from highway_sumo.sim.idm import Idm
from highway_sumo.sim.mobil import Mobil
from highway_sumo.sim.snapshot import TrafficSnapshot, VehicleState

FREE_ROAD = {"traffic": {"source": "scripted", "actors": []}, "simulation": {"episode_s": 12.0},
             "ego": {"initial_speed_mps": [20.0, 20.0]}}


def test_the_tuned_reference_drives_with_its_own_parameters_and_the_traffic_with_the_paper_s(make_env):
    overrides = tuned_reference_overrides()
    own = overrides["reference_driver"]
    config = make_config(FREE_ROAD, **overrides)
    mobil = Mobil.for_reference_ego(config, Idm(config))
    assert mobil.politeness == own["politeness"] and mobil.a_threshold == own["a_threshold"]
    assert mobil.own_idm.time_headway == own["time_headway_s"] and mobil.idm.time_headway == config.idm.time_headway_s
    # on a free road it settles at its own desired speed, not at ego.max_speed_mps (the untuned reference's v0)
    env = make_env(config)
    summary, infos = run_episode(env, lambda obs, info: 1, 0)
    assert infos[-1]["speed"] == pytest.approx(own["desired_speed_mps"], abs=1.0)
    assert own["desired_speed_mps"] < config.ego.max_speed_mps - 1.0
    # its MOBIL weighs its own gain with its own IDM: a leader 30 m ahead at 15 m/s, the next lane free
    snap = TrafficSnapshot([VehicleState("ego", 1, 100.0, 25.0, 40.0), VehicleState("slow", 1, 135.0, 15.0, 15.0)],
                           3, 5.0)
    assert mobil.own_accel(snap, snap.by_id["ego"], snap.by_id["slow"]) != \
        Mobil(config, Idm(config)).own_accel(snap, snap.by_id["ego"], snap.by_id["slow"])


def test_bad_reference_driver_keys_name_the_key():
    with pytest.raises(ConfigError, match="reference_driver.politeness"):
        make_config(reference_driver={"politeness": 2.0})
    with pytest.raises(ConfigError, match="reference_driver.desired_speed_mps 45 exceeds ego.max_speed_mps 40"):
        make_config(reference_driver={"desired_speed_mps": 45.0})


def _outcome(action, violations=0, distance=100.0, ttc=math.inf):
    return _Outcome(int(action), violations, violations > 0, ttc, distance)


def test_the_planner_takes_the_fastest_candidate_that_keeps_every_criterion():
    s = LookaheadSettings(lane_change_gain_m=2.0)
    outcomes = [_outcome(MetaAction.LANE_LEFT, distance=130.0), _outcome(MetaAction.IDLE, distance=120.0),
                _outcome(MetaAction.FASTER, violations=1, distance=140.0), _outcome(MetaAction.SLOWER, distance=90.0)]
    assert choose(outcomes, s, lane_change_allowed=True) == MetaAction.LANE_LEFT
    assert choose(outcomes, s, lane_change_allowed=False) == MetaAction.IDLE  # within the lane-change interval
    # a lane change must gain more than lane_change_gain_m; a tie stays IDLE
    close = [_outcome(MetaAction.LANE_LEFT, distance=121.0), _outcome(MetaAction.IDLE, distance=120.0),
             _outcome(MetaAction.FASTER, distance=120.0)]
    assert choose(close, s, True) == MetaAction.IDLE
    # nothing is safe: the fewest violations, then the longest time to collision
    unsafe = [_outcome(MetaAction.IDLE, violations=2, ttc=0.5), _outcome(MetaAction.SLOWER, violations=1, ttc=0.4),
              _outcome(MetaAction.LANE_RIGHT, violations=1, ttc=0.9)]
    assert choose(unsafe, s, True) == MetaAction.LANE_RIGHT
    assert set(LANE_CHANGES) == {MetaAction.LANE_LEFT, MetaAction.LANE_RIGHT}


def test_forked_and_replayed_look_ahead_decide_alike():
    """The fork of the mirror and a replay of the episode so far put a candidate in the same state: the
    planner makes the same decisions either way (here on the first 6 s of a cut-out)."""
    settings, overrides = load_settings()
    settings = LookaheadSettings(**{**settings.__dict__, "horizon_s": 3.0})
    concrete = sample(load_scenario("cut_out"), 1)
    config = scenario_config(EnvConfig(), concrete, **overrides).model_dump(mode="json")
    decisions = {}
    for forks in (True, False):
        planner = _Planner(settings)
        planner.forks = forks
        planner.start(config, concrete.seed)
        actions = []
        try:
            for _ in range(6):
                actions.append(planner.decide(list(planner.history), planner.info["distance"]))
        finally:
            planner.close()
        decisions[forks] = actions
    assert decisions[True] == decisions[False]


def test_the_planner_passes_samples_the_competent_driver_cannot_and_its_mirror_keeps_up(tmp_path):
    """Cut-out 1 reveals a stopped car inside the competent driver's stopping distance: the planner, which
    sees it coming, changes lanes in time. Every decision checks that its mirror is where the episode is."""
    from highway_sumo.evaluation.scenarios import run_scenarios

    families, samples = run_scenarios(["lookahead"], ["cut_out"], samples=2, first_sample=1, out_dir=None)
    assert samples["passed"].all(), samples["reasons"].tolist()
    assert not samples.iloc[0]["avoidable"]  # the competent driver collided there
    act, _ = fixed_policy("lookahead", 0)
    act.close()


def test_the_timer_asks_a_lane_change_every_10_s_left_then_right_and_sees_nothing():
    from types import SimpleNamespace

    from highway_sumo.agents.reference import fixed_policy, layer_overrides

    timer, overrides = fixed_policy("timer", 0)
    assert overrides == {}
    timer.start_episode(SimpleNamespace(simulation=SimpleNamespace(policy_period_s=1.0)), 7)
    actions = [timer(None, {}) for _ in range(31)]  # it reads neither the observation nor the info
    asked = {k: a for k, a in enumerate(actions) if a != 1}
    assert asked == {0: 0, 10: 2, 20: 0, 30: 2}  # LANE_LEFT at 0 s, LANE_RIGHT at 10 s, ...
    timer.start_episode(SimpleNamespace(simulation=SimpleNamespace(policy_period_s=0.5)), 8)
    assert [timer(None, {}) for _ in range(21)].index(2) == 20  # every 10 s of the episode, not every 10 steps
    for name in ("idle_layer", "timer_layer"):
        assert fixed_policy(name, 0)[1] == layer_overrides()
    assert layer_overrides()["ego.longitudinal_safety"] == "rss"
