"""Our time to collision against SUMO's own SSM device (sumo.ssm_output), on the same run."""

import pytest
import sumolib

from highway_sumo.errors import ConfigError


def _conflicts(path):
    return {c.foe: c for c in sumolib.xml.parse(str(path), "conflict")}


@pytest.mark.parametrize("final_speed, ego", [(8.0, {"driver": "competent"}), (0.0, {"driver": "competent"}),
                                              (5.0, {"longitudinal_safety": "idm"})])
def test_our_minimum_ttc_is_sumo_s(make_env, tmp_path, final_speed, ego):
    """The ego closes in on a leader that brakes to ``final_speed``: SUMO's SSM device logs the conflict, and
    its minimum TTC is the one sim/safety.py measured, to SSM's two decimals."""
    lead = {"id": "lead", "lane": 1, "position_m": 40.0, "speed_mps": 20.0,
            "speed_changes": [{"at_s": 1.0, "speed_mps": final_speed, "rate_mps2": 6.0}]}
    env = make_env(traffic={"source": "scripted", "actors": [lead]}, simulation={"episode_s": 10.0},
                   ego={"initial_speed_mps": [20.0, 20.0], "start_position_m": 200.0, "start_lane": 1, **ego},
                   sumo={"ssm_output": str(tmp_path / "ssm_{seed}.xml"), "ssm_thresholds": [10.0, 3.0, 2.0]},
                   measure_safety=True)
    env.reset(seed=3)
    done = False
    while not done:
        _, _, terminated, truncated, info = env.step(1)
        done = terminated or truncated
    ours = info["safety"]["min_ttc_s"]
    env.close()  # SUMO writes the log when the episode's simulation closes
    conflict = _conflicts(tmp_path / "ssm_3.xml")["lead"]
    assert ours < 10.0
    assert float(conflict.minTTC[0].value) == pytest.approx(ours, abs=0.006)


def test_a_bad_ssm_output_names_the_key(make_env):
    with pytest.raises(ConfigError, match=r"sumo.ssm_output.*only \{episode\} and \{seed\}"):
        make_env(sumo={"ssm_output": "runs/ssm_{run}.xml"})
