"""Gymnasium's asynchronous vector env: one SUMO per worker process, auto-reset, a clean close."""

import gymnasium as gym
import numpy as np

import highway_sumo
from highway_sumo.env.actions import MetaAction


def test_async_vector_env_steps_through_auto_resets_and_closes():
    envs = gym.make_vec(highway_sumo.ENV_ID, num_envs=2, vectorization_mode="async",
                        simulation={"episode_s": 3.0}, traffic={"vehicles": 6})
    try:
        obs, info = envs.reset(seed=[0, 1])
        assert obs.shape == (2, 6, 5) and list(info["seed"]) == [0, 1]
        ends = 0
        for _ in range(9):  # three 3-step episodes, each followed by its reset step
            obs, _, terminated, truncated, info = envs.step(np.array([MetaAction.IDLE, MetaAction.FASTER]))
            ends += int(np.sum(terminated | truncated))
        assert ends >= 4 and info["reward_terms"]["speed"].shape == (2,)
    finally:
        envs.close(terminate=True)
    assert envs.closed
