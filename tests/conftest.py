"""Shared fixtures. libsumo holds one simulation per process, so every env a test makes is closed after it."""

from __future__ import annotations

import pytest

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
    """Nets built on the fly go to a per-session cache, not the user's."""
    monkeypatch.setenv("HIGHWAY_SUMO_CACHE", str(tmp_path_factory.getbasetemp() / "cache"))
