"""Episodes driven in worker processes give the very tables one process gives (rollout/pool.py)."""

from pathlib import Path

import pandas as pd
import pytest

from highway_sumo.errors import ConfigError
from highway_sumo.evaluation.evaluate import evaluate

SHORT = {"simulation.episode_s": 5.0}


def _tables(out):
    return {name: pd.read_csv(out / name) for name in ("episodes.csv", "actions.csv", "summary.csv")}


@pytest.mark.parametrize("policy", ["reference", "random"])
def test_two_workers_write_the_tables_of_one(tmp_path, policy):
    # 7 episodes: two chunks of the rollout and a short third, so order and the uneven tail are both tried
    one = _tables(evaluate(policy, episodes=7, out_dir=tmp_path / "one", env_overrides=SHORT)[1])
    two = _tables(evaluate(policy, episodes=7, out_dir=tmp_path / "two", env_overrides=SHORT, workers=2)[1])
    for name in one:
        pd.testing.assert_frame_equal(one[name], two[name], obj=name)
    assert one["episodes.csv"]["seed"].is_monotonic_increasing
    if policy == "random":  # a degenerate control that really acts at random: not one action throughout
        assert one["actions.csv"]["action"].nunique() > 1


def test_a_random_episode_is_the_same_after_any_other(tmp_path):
    # the random driver draws from each episode's own stream: an episode does not depend on what came first
    both = _tables(evaluate("random", seeds=[1_000_000_000, 1_000_000_001], out_dir=tmp_path / "a",
                            env_overrides=SHORT)[1])["actions.csv"]
    alone = _tables(evaluate("random", seeds=[1_000_000_001], out_dir=tmp_path / "b",
                             env_overrides=SHORT)[1])["actions.csv"]
    second = both[both["seed"] == 1_000_000_001].drop(columns="episode").reset_index(drop=True)
    pd.testing.assert_frame_equal(second, alone.drop(columns="episode"))


def test_no_workers_is_refused_by_name(tmp_path):
    with pytest.raises(ConfigError, match="workers=0: at least one process"):
        evaluate("reference", episodes=1, out_dir=tmp_path, env_overrides=SHORT, workers=0)


PROBE = """
import ctypes
import signal

from tqdm import tqdm

from highway_sumo.rollout.pool import in_order  # the package first, as the highway-sumo command has it


def death_signal():
    value = ctypes.c_int(0)
    ctypes.CDLL("libc.so.6").prctl(2, ctypes.byref(value), 0, 0, 0)  # PR_GET_PDEATHSIG
    return value.value


if __name__ == "__main__":
    with tqdm(total=2, disable=True) as bar:
        print(in_order(death_signal, [(), ()], 2, bar, [1, 1]) == [signal.SIGKILL] * 2)
"""


@pytest.mark.skipif(not Path("/proc").is_dir(), reason="prctl is Linux's")
def test_a_rollout_worker_ends_with_the_process_that_started_it(tmp_path):
    """A worker of a command that imported the package before it started its pool (as every highway-sumo
    command does) asks the kernel for SIGKILL at its parent's death."""
    import subprocess
    import sys

    script = tmp_path / "probe.py"
    script.write_text(PROBE)
    proc = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert proc.stdout.strip() == "True"
