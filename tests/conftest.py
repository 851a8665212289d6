"""Shared fixtures. libsumo holds one simulation per process, so every env a test makes is closed after it."""

from __future__ import annotations

import pytest
import yaml

from highway_sumo.env.highway_env import HighwaySumoEnv


@pytest.fixture
def make_env():
    made: list[HighwaySumoEnv] = []

    def _make(config=None, **overrides) -> HighwaySumoEnv:
        env = HighwaySumoEnv(config, **overrides)
        made.append(env)
        return env

    yield _make
    for env in made:
        env.close()


@pytest.fixture(autouse=True)
def _private_cache(tmp_path_factory, monkeypatch):
    """Nets built on the fly go to a per-session cache, not the user's; Stable-Baselines3's logger
    folders (SB3-DATE, in /tmp by default) go to the session's temporary folder too."""
    monkeypatch.setenv("HIGHWAY_SUMO_CACHE", str(tmp_path_factory.getbasetemp() / "cache"))
    monkeypatch.setenv("SB3_LOGDIR", str(tmp_path_factory.getbasetemp() / "sb3"))


# A small agent and a short scenario, so that training tests take seconds.
SMALL_AGENT = {
    "name": "smoke",
    "env": {"config": None, "overrides": {"simulation": {"episode_s": 15.0}, "traffic": {"vehicles": 12}}},
    "network": {"kind": "dueling", "trunk": [32], "stream_units": 16, "aggregation": "max"},
    "dqn": {"batch_size": 16, "buffer_size": 2000, "warmup_frames": 32, "epsilon_anneal_frames": 300,
            "hard_update_period": 20},
    "training": {"episodes": 6, "seed": 3, "workers": 1, "frames_per_batch": 10, "checkpoint_every_episodes": 2},
    "evaluation": {"episodes": 3},
}


@pytest.fixture
def agent_yaml(tmp_path):
    def _write(**sections):
        data = {k: (dict(v, **sections.get(k, {})) if isinstance(v, dict) else sections.get(k, v))
                for k, v in SMALL_AGENT.items()}
        path = tmp_path / f"agent_{len(list(tmp_path.glob('agent_*.yaml')))}.yaml"
        path.write_text(yaml.safe_dump(data))
        return path

    return _write
