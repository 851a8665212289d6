"""The episode-metric table (env/metrics.py) against the env that fills it and the tables that read it."""

import pytest

import highway_sumo  # noqa: F401  (registers the env)
from highway_sumo.agents.torchrl_env import INFO_KEYS
from highway_sumo.env.metrics import EPISODE_METRICS, NUMERIC, summarise_episode
from highway_sumo.rollout.episode import drive


@pytest.fixture(scope="module")
def short_episode():
    return next(drive(None, lambda obs, info: 3, [0], overrides={"simulation.episode_s": 4.0}))


def test_every_metric_comes_from_an_info_key_the_env_gives(short_episode):
    _, infos = short_episode
    for info in infos:
        missing = [m.info for m in EPISODE_METRICS if m.info is not None and m.info not in info]
        assert not missing, missing


def test_an_episode_summary_holds_every_metric_and_nothing_else(short_episode):
    summary, infos = short_episode
    assert list(summary) == [m.name for m in EPISODE_METRICS]
    assert summary["steps"] == len(infos) - 1 == 4
    assert summary["normalised_return"] == pytest.approx(sum(i["normalised_reward"] for i in infos[1:]))
    assert summary["distance"] == infos[-1]["distance"] > 0 and summary["stranded"] is False


def test_training_tensors_carry_every_numeric_metric():
    assert {m.info for m in NUMERIC if m.info} <= set(INFO_KEYS)


def test_sums_and_last_values_follow_the_table():
    infos = [{}, *({"normalised_reward": 0.5, "mean_speed": s, "distance": 10.0 * s, "collision": s == 3,
                    "collision_partner": "", "collision_type": "", "arrived": False, "stranded": False,
                    "lane_changes": 1} for s in (1, 2, 3))]
    summary = summarise_episode([1.0, 2.0, 3.0], infos)
    assert summary == {"return": 6.0, "normalised_return": 1.5, "steps": 3, "mean_speed": 3.0, "distance": 30.0,
                       "collision": True, "collision_partner": "", "collision_type": "", "arrived": False,
                       "stranded": False, "lane_changes": 3}
