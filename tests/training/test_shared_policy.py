"""Parameter sharing: one policy trained from several cars of the ring at once (training.controlled_vehicles),
in real SUMO."""

import pandas as pd
import pytest
import torch

from highway_sumo.config import load_agent_config
from highway_sumo.errors import ConfigError
from highway_sumo.training.train import train

RING = {"config": "ring", "overrides": {"traffic": {"warmup_s": 30.0}, "simulation": {"episode_s": 8.0}}}
SHARED = {"controlled_vehicles": 3, "episodes": 6, "checkpoint_every_episodes": 3}


def test_a_shared_policy_learns_from_every_car(agent_yaml, tmp_path):
    agent, env = load_agent_config(agent_yaml(env=RING, training=SHARED))
    run = train(agent, env, tmp_path / "run", progress=False)
    metrics = pd.read_csv(run.metrics)
    # one row per agent's episode: the ego (0) and the two other cars, side by side on one simulation's seed
    assert list(metrics["episode"]) == [1, 2, 3, 4, 5, 6]
    assert list(metrics["worker"]) == [0, 1, 2, 0, 1, 2]
    assert list(metrics["seed"]) == [3_000_000] * 3 + [3_000_001] * 3
    assert (metrics["steps"] == 8).all()
    assert metrics.groupby("seed")["distance"].nunique().eq(3).all()  # three cars, three different drives
    state = torch.load(run.checkpoint, weights_only=False)
    # every car's transitions, 3 per simulated second (and the batch that ended the run went on into a third)
    stored = state["agent"]["replay"]["_storage"]["_len"]
    assert stored == state["frames"] and 48 <= stored < 48 + 9 and stored % 3 == 0
    observations = state["agent"]["replay"]["_storage"]["_storage"]["observation"][:stored]
    assert len(torch.unique(observations, dim=0)) > stored * 0.9  # three cars' views, not one car's copied
    assert state["updates"] > 0 and state["next_seed_index"] == [2]


def test_a_shared_run_ends_and_checkpoints_between_whole_simulation_episodes(agent_yaml, tmp_path):
    # 5 rows asked, checkpoints every 2: the run ends with the whole second episode (6 rows), and no
    # checkpoint ever split one (a resume would replay a seed some of whose agents were recorded)
    agent, env = load_agent_config(agent_yaml(env=RING, training={**SHARED, "episodes": 5,
                                                                   "checkpoint_every_episodes": 2}))
    run = train(agent, env, tmp_path / "run", progress=False)
    assert len(pd.read_csv(run.metrics)) == 6
    assert torch.load(run.checkpoint, weights_only=False)["episodes"] == 6
    longer, _ = load_agent_config(agent_yaml(env=RING, training={**SHARED, "episodes": 5,
                                                                  "checkpoint_every_episodes": 2}),
                                  **{"training.episodes": 9})
    resumed = pd.read_csv(train(longer, env, tmp_path / "run", resume=True, progress=False).metrics)
    assert list(resumed["episode"]) == list(range(1, 10))
    assert list(resumed["seed"]) == [3_000_000] * 3 + [3_000_001] * 3 + [3_000_002] * 3


def test_the_same_seed_trains_the_same_shared_policy(agent_yaml, tmp_path):
    agent, env = load_agent_config(agent_yaml(env=RING, training=SHARED))
    a = pd.read_csv(train(agent, env, tmp_path / "a", progress=False).metrics)
    b = pd.read_csv(train(agent, env, tmp_path / "b", progress=False).metrics)
    columns = ["worker", "seed", "return", "distance", "mean_loss", "epsilon"]
    pd.testing.assert_frame_equal(a[columns], b[columns], check_exact=True)


@pytest.mark.parametrize("change, named", [
    ({"env": {"config": None, "overrides": {}}}, "road.network straight"),
    ({"training": {**SHARED, "workers": 2}}, "training.workers 2"),
    ({"training": {**SHARED, "scenario_mix": {"share": 0.5, "scenarios": ["cut_in"]}}},
     "training.scenario_mix.share 0.5"),
])
def test_controlled_vehicles_needs_one_ring_simulation(agent_yaml, tmp_path, change, named):
    agent, env = load_agent_config(agent_yaml(**{"env": RING, "training": SHARED, **change}))
    with pytest.raises(ConfigError, match=f"training.controlled_vehicles 3 .*{named}"):
        train(agent, env, tmp_path / "run", progress=False)
    assert not (tmp_path / "run" / "metrics.csv").exists()
