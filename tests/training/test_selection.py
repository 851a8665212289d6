"""Model selection on validation seeds: candidates are kept without changing training, each is
scored on the validation seeds, the best becomes model.pt and the last stays in model_last.pt."""

import json

import pandas as pd
import pytest
import torch

from highway_sumo.agents.dqn import build_actor
from highway_sumo.agents.dqn_loss import q_network
from highway_sumo.agents.torchrl_env import env_spaces
from highway_sumo.config import load_agent_config
from highway_sumo.env.highway_env import HighwaySumoEnv
from highway_sumo.errors import ArgumentError
from highway_sumo.rollout.episode import run_episode
from highway_sumo.training.greedy import greedy_policy
from highway_sumo.seeds import validation_seeds
from highway_sumo.training.run_files import RunFolderError
from highway_sumo.training.selection import select_model
from highway_sumo.training.train import train


def test_selection_keeps_training_as_it_was_and_picks_the_best_candidate(agent_yaml, tmp_path):
    plain_agent, env = load_agent_config(agent_yaml())
    plain = train(plain_agent, env, tmp_path / "plain", progress=False)
    agent, env = load_agent_config(agent_yaml(training={"validation": {"episodes": 3, "every_episodes": 4}}))
    run = train(agent, env, tmp_path / "run", progress=False)

    # training is unchanged: the same episodes, and the last network is the plain run's model.pt
    assert pd.read_csv(run.metrics).drop(columns="wall_time_s").equals(
        pd.read_csv(plain.metrics).drop(columns="wall_time_s"))
    assert run.last_model.read_bytes() == plain.model.read_bytes()
    assert sorted(p.name for p in run.candidates.iterdir()) == ["episode_000004.pt", "episode_000006.pt"]

    scores = pd.read_csv(run.validation)
    assert list(scores["episode"]) == [4, 6] and scores["selected"].sum() == 1
    best = scores.sort_values(["collisions", "normalised_return"], ascending=[True, False]).iloc[0]
    assert bool(best["selected"])
    assert run.model.read_bytes() == run.candidate(int(best["episode"])).read_bytes()
    assert json.loads(run.summary.read_text())["model_episodes"] == [best["episode"]]

    # the scores are the candidates' own greedy episodes on the validation seeds
    act = greedy_policy(run, run.candidate(6))
    with HighwaySumoEnv(env) as check:
        episodes = [run_episode(check, act, seed)[0] for seed in validation_seeds(3)]
    last = scores.set_index("episode").loc[6]
    assert last["collisions"] == sum(e["collision"] for e in episodes)
    assert last["normalised_return"] == pytest.approx(sum(e["normalised_return"] for e in episodes) / 3)

    # selected again with other episodes, every candidate in full: model_last.pt still holds the last network
    select_model(run, episodes=2, stop_hopeless=False)
    assert run.last_model.read_bytes() == plain.model.read_bytes()
    serial = pd.read_csv(run.validation)
    assert serial["validation_episodes"].eq(2).all() and not serial["stopped"].any()

    # scored in two worker processes (each its own SUMO): the very same numbers and choice
    run.validation.unlink()
    select_model(run, episodes=2, workers=2, stop_hopeless=False)
    assert pd.read_csv(run.validation).equals(serial)
    assert run.read_config()[0].training.validation.workers == 1  # the workers are not a setting of model.pt


def test_an_ensemble_acts_on_the_mean_q_values_and_is_checked_on_further_seeds(agent_yaml, tmp_path):
    agent, env = load_agent_config(agent_yaml(training={"validation": {"episodes": 2, "every_episodes": 3}}))
    run = train(agent, env, tmp_path / "run", progress=False)
    scores = pd.read_csv(run.validation)
    assert list(scores["episode"]) == [3, 6]

    selection = select_model(run, ensemble=2, check_episodes=2)
    # the scores are reused (same candidates, same episodes), both networks are model.pt's
    assert selection.scores.drop(columns="selected").equals(scores.drop(columns="selected"))
    assert sorted(selection.episodes) == [3, 6] and pd.read_csv(run.validation)["selected"].all()

    # the ensemble's Q-values are the mean of its members' Q-values
    state = torch.load(run.model, weights_only=False)
    assert state["members"] == 2 and sorted(state["episodes"]) == [3, 6]
    with HighwaySumoEnv(env) as check:
        obs, info = check.reset(seed=validation_seeds(1)[0])
    observation = torch.as_tensor(obs)

    def q_values(path):
        state = torch.load(path, weights_only=False)
        actor = build_actor(agent, tuple(state["observation_shape"]), env_spaces(env)[1], state.get("members", 1))
        actor.load_state_dict(state["actor"])
        return q_network(actor)(observation)

    mean = (q_values(run.candidate(3)) + q_values(run.candidate(6))) / 2
    assert torch.allclose(q_values(run.model), mean)

    # the check drives model.pt on the two validation seeds after the two it was chosen on
    act = greedy_policy(run)
    with HighwaySumoEnv(env) as check:
        episodes = [run_episode(check, act, seed)[0] for seed in validation_seeds(4)[2:]]
    saved = json.loads(run.model_validation.read_text())
    assert saved == selection.check and saved["validation_episodes"] == 2
    assert saved["collisions"] == sum(e["collision"] for e in episodes)
    assert saved["normalised_return"] == pytest.approx(sum(e["normalised_return"] for e in episodes) / 2)

    # the run folder describes its model.pt: the settings in config.yaml, the choice in the summary
    validation = run.read_config()[0].training.validation
    assert (validation.ensemble, validation.check_episodes) == (2, 2)
    summary = json.loads(run.summary.read_text())
    assert sorted(summary["model_episodes"]) == [3, 6] and summary["model_validation"] == saved

    # chosen again as one network: model.pt is the best candidate's file, the old check is gone
    single = select_model(run, ensemble=1, check_episodes=0)
    assert run.model.read_bytes() == run.candidate(single.episodes[0]).read_bytes()
    assert single.check is None and not run.model_validation.exists()
    assert json.loads(run.summary.read_text())["model_episodes"] == single.episodes


def test_selection_without_candidates_or_episodes_is_named(agent_yaml, tmp_path):
    agent, env = load_agent_config(agent_yaml())
    run = train(agent, env, tmp_path / "run", progress=False)
    with pytest.raises(RunFolderError, match="training.validation.episodes of .* is 0"):
        select_model(run)
    with pytest.raises(RunFolderError, match="holds no candidate networks"):
        select_model(run, episodes=2)


def test_the_collision_limit_lets_a_candidate_with_a_few_collisions_win_on_return():
    from highway_sumo.training.selection import ranked_candidates

    scores = pd.DataFrame({"episode": [100, 200, 300, 400], "validation_episodes": 100,
                           "collisions": [0, 1, 2, 0], "normalised_return": [70.0, 80.0, 90.0, 75.0]})
    assert scores.loc[ranked_candidates(scores, 0.0)[0], "episode"] == 400  # collision-free only: the best of 100, 400
    assert scores.loc[ranked_candidates(scores, 0.01)[0], "episode"] == 200  # 1 in 100 allowed
    assert scores.loc[ranked_candidates(scores, 0.02)[0], "episode"] == 300
    unsafe = scores.assign(collisions=[5, 3, 3, 9])
    assert unsafe.loc[ranked_candidates(unsafe, 0.01)[0], "episode"] == 300  # none within: fewest, then return
    # an ensemble's members: those within the limit by return, then the others by fewest collisions
    assert list(scores.loc[ranked_candidates(scores, 0.01), "episode"]) == [200, 400, 100, 300]
    assert list(unsafe.loc[ranked_candidates(unsafe, 0.03), "episode"]) == [300, 200, 100, 400]


def test_within_the_limit_fewer_failed_scenario_samples_rank_first():
    from highway_sumo.training.selection import ranked_candidates

    scores = pd.DataFrame({"episode": [100, 200, 300], "validation_episodes": 100, "collisions": [0, 1, 5],
                           "normalised_return": [70.0, 80.0, 90.0], "scenario_failures": [1, 3, 0]})
    assert list(scores.loc[ranked_candidates(scores, 0.01), "episode"]) == [100, 200, 300]  # 300 is over the limit
    plain = scores.drop(columns="scenario_failures")
    assert list(plain.loc[ranked_candidates(plain, 0.01), "episode"]) == [200, 100, 300]  # by return alone


def test_candidates_are_scored_on_critical_scenarios_as_the_scenarios_command_judges(agent_yaml, tmp_path):
    from highway_sumo.rollout.samples import play_sample
    from highway_sumo.env.scenarios import load_scenario, sample
    from highway_sumo.seeds import VALIDATION_SAMPLE_BASE

    agent, env = load_agent_config(agent_yaml(training={"validation": {"episodes": 2, "every_episodes": 3}}))
    run = train(agent, env, tmp_path / "run", progress=False)
    with pytest.raises(ArgumentError, match="scenario_samples=2: .*only with scenarios to drive"):
        select_model(run, scenario_samples=2)
    select_model(run, scenario_samples=2, scenarios=("stopped_vehicle",))
    scores = pd.read_csv(run.validation).set_index("episode")
    assert scores["scenario_samples"].eq(2).all()
    act = greedy_policy(run, run.candidate(6))
    expected = sum(not play_sample(act, sample(load_scenario("stopped_vehicle"), VALIDATION_SAMPLE_BASE + k),
                                   env)["passed"] for k in range(2))
    assert scores.loc[6, "scenario_failures"] == expected
    agent_after, _ = run.read_config()
    assert agent_after.training.validation.scenarios == ("stopped_vehicle",)
    assert agent_after.training.validation.scenario_samples == 2


def test_stopping_hopeless_candidates_chooses_the_same_model(agent_yaml, tmp_path):
    """A candidate stops once it collided more often than the limit allows and than each of `ensemble`
    candidates scored in full: model.pt is the one scoring all in full chooses, and so are the full rows."""
    agent, env = load_agent_config(agent_yaml(
        training={"episodes": 8, "validation": {"episodes": 6, "every_episodes": 2, "ensemble": 1}}))
    run = train(agent, env, tmp_path / "run", progress=False)
    chosen, hopeless = run.model.read_bytes(), pd.read_csv(run.validation)
    run.validation.unlink()
    select_model(run, stop_hopeless=False)
    everything = pd.read_csv(run.validation)
    assert run.model.read_bytes() == chosen
    assert not everything["stopped"].any() and everything["validation_episodes"].eq(6).all()
    full = ~hopeless["stopped"]
    assert hopeless[full].drop(columns="selected").equals(everything[full].drop(columns="selected"))
    stopped = hopeless[hopeless["stopped"]]
    assert len(stopped) and (stopped["validation_episodes"] < 6).all()
    # each stopped one collided more often than the limit (0 here) and than the best scored in full
    assert (stopped["collisions"] > hopeless[full]["collisions"].min()).all()
