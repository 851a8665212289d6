"""What RL users expect of a Gymnasium env: registered variants with a time limit, configs as
dicts, names or YAML that dump back, pickling, SB3's SubprocVecEnv, and shipped configs by name."""

import pickle
import warnings
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import yaml

import highway_sumo
from highway_sumo.config import config_path, load_agent_config, load_config, load_experiment_config
from highway_sumo.errors import ConfigError

SHORT = {"simulation": {"episode_s": 5.0}, "traffic": {"vehicles": 8}}


def test_registered_variants_use_their_shipped_configs():
    made = {}
    for env_id in highway_sumo.VARIANTS:
        env = gym.make(env_id)
        assert env.spec.max_episode_steps == (300 if env_id == "HighwaySumo-ring-v0" else 100)  # the ring's 300 s
        made[env_id] = env.unwrapped.config
        env.close()
    paper = made["HighwaySumo-v0"]
    assert paper == load_config()
    assert made["HighwaySumo-dense-v0"].traffic.vehicles == 40
    assert made["HighwaySumo-lanes-v0"].observation.layout == "lanes"
    assert made["HighwaySumo-ring-v0"].road.network == "ring" and made["HighwaySumo-ring-v0"].traffic.vehicles == 21
    assert made["HighwaySumo-lc2013-v0"].mobil.model == "lc2013"
    assert made["HighwaySumo-grid-v0"].observation.type == "occupancy_grid"
    assert made["HighwaySumo-ttc-v0"].observation.type == "time_to_collision"
    assert made["HighwaySumo-continuous-v0"].action.type == "continuous"
    # The study's "adaptability" scenario and the registered dense variant are one scenario.
    experiment, _ = load_experiment_config("paper")
    dense = load_config(**experiment.adaptability)
    assert dense == made["HighwaySumo-dense-v0"]


def test_spec_max_episode_steps_follows_the_configured_episode():
    env = gym.make(highway_sumo.ENV_ID, simulation={"episode_s": 200.0, "policy_period_s": 0.5})
    try:
        assert env.spec.max_episode_steps == 400  # not cut at the paper's 100 steps
    finally:
        env.close()


def test_config_dumps_to_yaml_and_reads_back(tmp_path):
    config = load_config(traffic={"density": 1.5}, sumo={"backend": "traci"})
    path = tmp_path / "env.yaml"
    path.write_text(config.to_yaml())
    assert load_config(path) == config
    assert yaml.safe_load(config.to_yaml())["traffic"]["density"] == 1.5


def test_pickled_env_is_a_new_env_with_the_same_config(make_env):
    env = make_env(**SHORT)
    env.reset(seed=2)
    first, *_ = env.step(1)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the copy's SUMO falls back to TraCI: this process has libsumo
        copy = pickle.loads(pickle.dumps(env))
    try:
        assert copy.config == env.config
        copy.reset(seed=2)
        again, *_ = copy.step(1)
        np.testing.assert_array_equal(first, again)
    finally:
        copy.close()


def test_stable_baselines3_subproc_vec_env_runs_and_closes():
    pytest.importorskip("stable_baselines3")
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import SubprocVecEnv

    # "module:id": each worker process imports highway_sumo (which registers the id) before making it.
    vec = make_vec_env(f"highway_sumo:{highway_sumo.ENV_ID}", n_envs=2, seed=0, vec_env_cls=SubprocVecEnv,
                       env_kwargs=SHORT)
    try:
        assert vec.reset().shape == (2, 6, 5)
        dones = 0
        for _ in range(6):
            _, _, done, _ = vec.step(np.array([1, 1]))
            dones += int(done.sum())
        assert dones == 2  # 5-step episodes, both ended once (and were reset by SB3)
    finally:
        vec.close()


def test_shipped_configs_load_by_name_from_any_folder(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    agent, env = load_agent_config("ddqn_best")
    assert agent.name == "ddqn_best" and env.observation.layout == "lanes"
    # Only product configs ship; an ablation row's config lives beside its table and loads by path.
    shipped = sorted(p.stem for p in (Path(highway_sumo.__file__).parent / "configs" / "agent").rglob("*.yaml"))
    assert shipped == ["ddqn", "ddqn_best", "ddqn_critical", "ddqn_gamma95", "ddqn_ring", "ddqn_ring_shared", "ddqn_rss", "ddqn_safe", "dqn"]
    row = Path(__file__).resolve().parents[2] / "docs/results/ablation/configs/ddqn_best_no_gap.yaml"
    assert load_agent_config(row)[0].name == "ddqn_best_no_gap"
    assert load_config("dense").traffic.vehicles == 40
    assert config_path("paper", "experiments").name == "paper.yaml"
    with pytest.raises(ConfigError, match="neither a config file nor a shipped agent config .*ddqn_best"):
        load_agent_config("no_such_agent")


def test_binary_yaml_is_named(tmp_path):
    path = tmp_path / "bad.yaml"
    path.write_bytes(b"\xff\xfe\x00\x81binary")
    with pytest.raises(ConfigError, match="bad.yaml is not a YAML text file"):
        load_config(path)
