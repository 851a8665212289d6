"""render_mode="rgb_array": frames of the road around the ego, and Gymnasium's RecordVideo on them."""

import gymnasium as gym
import numpy as np
import pytest

import highway_sumo
from highway_sumo.env.actions import MetaAction
from highway_sumo.env.render import CAR, EGO
from highway_sumo.errors import ConfigError


def test_rgb_array_frame_shows_the_ego_and_its_neighbours(make_env):
    env = make_env(render_mode="rgb_array", traffic={"placement": "per_lane", "vehicles_per_lane": 1,
                                                     "first_gap_m": [20.0, 20.0]})
    env.reset(seed=0)
    frame = env.render()
    assert frame.shape == (150, 600, 3) and frame.dtype == np.uint8
    ego_px = np.all(frame == EGO, axis=-1).sum()
    assert ego_px == pytest.approx(5.0 * 5 * 2.0 * 5, rel=0.25)  # a 5 m x 2 m car at 5 px/m
    assert np.all(frame == CAR, axis=-1).sum() >= 2 * ego_px  # cars ahead in the three lanes
    env.step(MetaAction.LANE_LEFT)
    rows = lambda f: np.flatnonzero(np.all(f == EGO, axis=-1).any(axis=1))  # noqa: E731
    assert rows(env.render()).mean() < rows(frame).mean() - 15  # one lane (4 m = 20 px) up: to the left


def test_unsupported_render_mode_is_named():
    with pytest.raises(ConfigError, match="render_mode 'ansi' is not supported"):
        highway_sumo.env.highway_env.HighwaySumoEnv(render_mode="ansi")


def test_record_video_writes_a_file(tmp_path):
    env = gym.make(highway_sumo.ENV_ID, render_mode="rgb_array", simulation={"episode_s": 4.0},
                   traffic={"vehicles": 6})
    env = gym.wrappers.RecordVideo(env, str(tmp_path), episode_trigger=lambda k: True, disable_logger=True)
    try:
        env.reset(seed=0)
        done = False
        while not done:
            _, _, terminated, truncated, _ = env.step(MetaAction.IDLE)
            done = terminated or truncated
    finally:
        env.close()
    videos = list(tmp_path.glob("*.mp4"))
    assert len(videos) == 1 and videos[0].stat().st_size > 1000
