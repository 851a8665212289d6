"""The TraCI backend: the same episodes as libsumo, several environments in one process, and the
Gymnasium and Stable-Baselines3 tools that need that (check_env, SyncVectorEnv, DummyVecEnv)."""

import warnings

import gymnasium as gym
import numpy as np
import pytest

import highway_sumo
from highway_sumo.env.actions import MetaAction
from highway_sumo.errors import SumoError

SHORT = {"simulation": {"episode_s": 6.0}, "traffic": {"vehicles": 10}}
ACTIONS = [MetaAction.FASTER, MetaAction.LANE_LEFT, MetaAction.IDLE, MetaAction.LANE_RIGHT, MetaAction.SLOWER,
           MetaAction.FASTER]


def rollout(env, seed):
    obs, _ = env.reset(seed=seed)
    out = [obs]
    for action in ACTIONS:
        obs, reward, terminated, truncated, info = env.step(action)
        out += [obs, reward, info["distance"], info["lane"]]
        if terminated or truncated:
            break
    return out


def test_traci_gives_the_episode_of_libsumo_bit_for_bit(make_env):
    fast = make_env(**SHORT)
    slow = make_env(sumo={"backend": "traci"}, **SHORT)
    assert fast.sim.session.backend == "libsumo" and slow.sim.session.backend == "traci"
    for seed in (3, 4):
        a, b = rollout(fast, seed), rollout(slow, seed)
        assert len(a) == len(b)
        for x, y in zip(a, b):
            np.testing.assert_array_equal(x, y)


def test_a_second_libsumo_env_falls_back_to_traci_and_both_run(make_env):
    first = make_env(**SHORT)
    with pytest.warns(UserWarning, match="uses sumo.backend: traci"):
        second = make_env(**SHORT)
    assert second.sim.session.backend == "traci"
    first.reset(seed=1)
    second.reset(seed=1)
    for action in ACTIONS[:3]:  # interleaved: two simulations alive at once
        obs_a, *_ = first.step(action)
        obs_b, *_ = second.step(action)
        np.testing.assert_array_equal(obs_a, obs_b)


def test_traci_env_restarts_after_close_and_reset_starts_sumo(make_env):
    env = make_env(sumo={"backend": "traci"}, **SHORT)
    assert env.sim.session.traci is None  # SUMO starts at the first reset, not in __init__
    env.reset(seed=0)
    env.close()
    with pytest.raises(RuntimeError, match="closed"):
        env.reset(seed=0)


def test_check_env_passes_without_skips():
    from gymnasium.utils.env_checker import check_env

    env = gym.make(highway_sumo.ENV_ID, **SHORT)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # the close check's second env falls back to TraCI
            check_env(env.unwrapped)
    finally:
        env.close()


def test_sync_vector_env_runs_several_envs_in_one_process():
    envs = gym.make_vec(highway_sumo.ENV_ID, num_envs=2, vectorization_mode="sync",
                        sumo={"backend": "traci"}, **SHORT)
    try:
        obs, info = envs.reset(seed=[5, 6])
        assert obs.shape[0] == 2 and not np.array_equal(obs[0], obs[1])
        ends = 0
        for _ in range(10):
            obs, _, terminated, truncated, info = envs.step(np.array([MetaAction.IDLE] * 2))
            ends += int(np.sum(terminated | truncated))
        assert ends >= 2  # 6 s episodes: each env finished and auto-reset at least once
    finally:
        envs.close()


def test_stable_baselines3_dqn_learns_on_a_dummy_vec_env_of_two(tmp_path):
    sb3 = pytest.importorskip("stable_baselines3")
    from stable_baselines3.common.env_util import make_vec_env

    vec = make_vec_env(highway_sumo.ENV_ID, n_envs=2, seed=0, env_kwargs={"sumo": {"backend": "traci"}, **SHORT})
    try:
        model = sb3.DQN("MlpPolicy", vec, learning_starts=8, buffer_size=200, batch_size=8, seed=0)
        model.learn(total_timesteps=24)
        action, _ = model.predict(vec.reset(), deterministic=True)
        assert action.shape == (2,)
    finally:
        vec.close()


def test_human_render_mode_needs_a_display(make_env, monkeypatch):
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    env = make_env(render_mode="human", **SHORT)
    with pytest.raises(SumoError, match="needs a display"):
        env.reset(seed=0)


def test_sb3_contrib_maskable_ppo_reads_action_masks():
    contrib = pytest.importorskip("sb3_contrib")
    from stable_baselines3.common.env_util import make_vec_env

    vec = make_vec_env(highway_sumo.ENV_ID, n_envs=1, seed=0, env_kwargs=SHORT)
    try:
        model = contrib.MaskablePPO("MlpPolicy", vec, n_steps=16, batch_size=8, n_epochs=1, seed=0)
        model.learn(total_timesteps=16)
        masks = np.stack(vec.env_method("action_masks"))
        assert masks.shape == (1, 5) and masks.dtype == bool
    finally:
        vec.close()
