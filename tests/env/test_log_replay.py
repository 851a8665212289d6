"""Log-replay traffic and FCD determinism."""

import pytest

from highway_sumo.env.actions import MetaAction
from highway_sumo.sim.fcd import read_fcd
from highway_sumo.sim.sumo_files import strip_generated_header


def _drive(make_env, fcd, actions, seed, **overrides):
    env = make_env(fcd_output=fcd, **overrides)
    env.reset(seed=seed)
    info = {}
    for a in actions:
        _, _, terminated, truncated, info = env.step(a)
        if terminated or truncated:
            break
    env.close()
    return info


@pytest.fixture
def recording(make_env, tmp_path):
    """A 30 s reference-model episode, in which some cars change lanes (traffic.source stays reactive)."""
    path = tmp_path / "recorded.xml"
    info = _drive(make_env, path, [MetaAction.IDLE] * 30, seed=7, ego={"driver": "reference"},
                  traffic={"placement": "per_lane", "vehicles_per_lane": 4, "gap_m": [60.0, 120.0],
                           "desired_speed_mps": [15.0, 30.0]})  # sparse, varied desired speeds: overtakes
    assert not info["collision"]
    fcd = read_fcd(path)
    cars = fcd[fcd["id"] != "ego"]
    assert (cars.groupby("id")["lane_index"].nunique() > 1).any(), "the recording should hold lane changes"
    return path, info


def test_replayed_traffic_follows_the_recording(make_env, tmp_path, recording):
    path, _ = recording
    replay_fcd = tmp_path / "replayed.xml"
    info = _drive(make_env, replay_fcd, [MetaAction.IDLE] * 30, seed=99, ego={"driver": "reference"},
                  traffic={"source": "fcd", "replay_fcd": str(path)})
    a, b = read_fcd(path), read_fcd(replay_fcd)
    both = a.merge(b, on=["time", "id"], suffixes=("_rec", "_rep"))
    assert len(both) == len(a) == len(b)
    cars = both[both["id"] != "ego"]
    assert (cars["x_rec"] - cars["x_rep"]).abs().max() < 1e-3
    assert (cars["y_rec"] - cars["y_rep"]).abs().max() < 1e-3
    assert (cars["lane_index_rec"] == cars["lane_index_rep"]).all()
    ego = both[(both["id"] == "ego") & (both["time"] == 0)]
    assert float(ego["x_rec"].iloc[0]) == pytest.approx(float(ego["x_rep"].iloc[0]))  # the ego starts as recorded
    assert not info["collision"]


def test_replayed_traffic_does_not_react_and_collisions_are_detected(make_env, tmp_path, recording):
    path, _ = recording
    replay_fcd = tmp_path / "replayed.xml"
    info = _drive(make_env, replay_fcd, [MetaAction.FASTER] * 30, seed=99,
                  traffic={"source": "fcd", "replay_fcd": str(path)})
    assert info["collision"] and info["collision_partner"].startswith("car")
    a, b = read_fcd(path), read_fcd(replay_fcd)
    cars = b[b["id"] != "ego"].merge(a, on=["time", "id"], suffixes=("_rep", "_rec"))
    assert (cars["x_rec"] - cars["x_rep"]).abs().max() < 1e-3  # nobody braked for the reckless ego


def test_same_seed_and_actions_reproduce_the_fcd_byte_for_byte(make_env, tmp_path):
    actions = [MetaAction.SLOWER, MetaAction.LANE_RIGHT, MetaAction.IDLE, MetaAction.FASTER, MetaAction.IDLE] * 3
    for fmt in ("csv", "xml"):
        first, second = tmp_path / f"a.{fmt}", tmp_path / f"b.{fmt}"
        _drive(make_env, first, actions, seed=4)
        _drive(make_env, second, actions, seed=4)
        if fmt == "csv":
            assert first.read_bytes() == second.read_bytes()
        else:  # the XML header comment holds the date and the output path
            strip = lambda p: strip_generated_header(p.read_text())  # noqa: E731
            assert strip(first) == strip(second)


def test_fcd_source_needs_a_file():
    from highway_sumo.config import make_config
    from highway_sumo.errors import ConfigError

    with pytest.raises(ConfigError, match="replay_fcd"):
        make_config(traffic={"source": "fcd"})
