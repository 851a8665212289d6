"""Replay: metrics from FCD alone agree with the environment's; pictures are written."""

import json

import pytest

from highway_sumo.env.actions import MetaAction
from highway_sumo.analysis.replay import fcd_metrics, replay
from highway_sumo.sim.fcd import FcdError, read_fcd


def _episode(make_env, tmp_path, actions, **overrides):
    env = make_env(fcd_output=tmp_path / "fcd.xml", **overrides)
    env.reset(seed=2)
    info, lane_changes = {}, 0
    for a in actions:
        _, _, terminated, truncated, info = env.step(a)
        lane_changes += info["lane_changes"]
        if terminated or truncated:
            break
    env.close()
    return info, lane_changes


def test_metrics_from_fcd_agree_with_the_environment(make_env, tmp_path):
    actions = [MetaAction.SLOWER, MetaAction.LANE_RIGHT, MetaAction.IDLE, MetaAction.FASTER, MetaAction.IDLE,
               MetaAction.LANE_LEFT] + [MetaAction.IDLE] * 6
    info, lane_changes = _episode(make_env, tmp_path, actions, traffic={"vehicles": 9})
    m = fcd_metrics(read_fcd(tmp_path / "fcd.xml"))
    assert m["distance"] == pytest.approx(info["distance"], abs=1e-3)
    assert m["mean_speed"] == pytest.approx(info["mean_speed"], abs=1e-3)
    assert m["lane_changes"] == lane_changes == 2
    assert m["duration_s"] == pytest.approx(info["time"])
    assert m["collision"] == info["collision"]
    assert sum(v for k, v in m.items() if k.startswith("time_in_lane_")) == pytest.approx(info["time"])


def test_collision_time_and_partner_from_fcd(make_env, tmp_path):
    info, _ = _episode(make_env, tmp_path, [MetaAction.FASTER] * 30,
                       traffic={"placement": "per_lane", "vehicles_per_lane": 1, "first_gap_m": [30.0, 30.0], "initial_speed_mps": [20, 20]},
                       mobil={"politeness": 0.0})
    assert info["collision"]
    m = fcd_metrics(read_fcd(tmp_path / "fcd.xml"))
    assert m["collision"] and m["collision_partner"] == info["collision_partner"]
    assert m["collision_time_s"] == pytest.approx(info["time"])
    assert m["min_gap_m"] < 0.5 and m["min_ttc_s"] < 1.0
    # the replay, by default in replay/fcd/ beside the FCD, marks the collision in its last frame in red
    _, out = replay(tmp_path / "fcd.xml")
    assert out == tmp_path / "replay" / "fcd"
    from PIL import Image

    with Image.open(out / "episode.gif") as gif:
        gif.seek(0)
        first = gif.convert("RGB").getpixel((1, 1))
        gif.seek(gif.n_frames - 1)
        last = gif.convert("RGB").getpixel((1, 1))
    assert last[0] > 200 and last[1] < 60 and first != last


def test_replay_writes_metrics_picture_and_animation(make_env, tmp_path):
    _episode(make_env, tmp_path, [MetaAction.IDLE] * 4, traffic={"vehicles": 6})
    metrics, out = replay(tmp_path / "fcd.xml", tmp_path / "replay")
    assert json.loads((out / "metrics.json").read_text())["distance"] == pytest.approx(metrics["distance"])
    for name in ("space_time.png", "episode.gif"):
        assert (out / name).stat().st_size > 1000
    from PIL import Image

    with Image.open(out / "episode.gif") as gif:
        assert gif.n_frames >= 20  # 4 s at 5 frames a second, plus the last instant


def test_a_bad_actions_file_is_named_before_anything_is_written(make_env, tmp_path):
    _episode(make_env, tmp_path, [MetaAction.IDLE] * 2, traffic={"vehicles": 4})
    actions = tmp_path / "actions.csv"
    actions.write_text("not,an,actions\n1,2,3\n")
    with pytest.raises(FcdError, match="not an actions table of evaluate"):
        replay(tmp_path / "fcd.xml", tmp_path / "replay", actions=actions)
    assert not (tmp_path / "replay").exists()


def test_the_animation_is_bounded_in_frames(make_env, tmp_path, monkeypatch):
    import highway_sumo.analysis.episode_figures as figures

    _episode(make_env, tmp_path, [MetaAction.IDLE] * 4, traffic={"vehicles": 4})
    monkeypatch.setattr(figures, "MAX_FRAMES", 8)
    _, out = replay(tmp_path / "fcd.xml", tmp_path / "replay")
    from PIL import Image

    with Image.open(out / "episode.gif") as gif:
        assert gif.n_frames <= 8 + 1  # the bound, plus the last instant
