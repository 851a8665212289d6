"""Candidates scored in a worker process while training goes on: the same scores, the same model.pt."""

import multiprocessing
import time

import pandas as pd

from highway_sumo.config import load_agent_config
from highway_sumo.training.scoring_while_training import ScoringWhileTraining
from highway_sumo.training.selection import select_model
from highway_sumo.training.train import train

VALIDATION = {"episodes": 6, "every_episodes": 2, "ensemble": 1}


def test_scores_from_the_worker_choose_the_same_model_newest_first(agent_yaml, tmp_path):
    agent, env = load_agent_config(agent_yaml(training={"episodes": 8, "validation": VALIDATION}))
    run = train(agent, env, tmp_path / "run", progress=False)
    after_training, chosen = pd.read_csv(run.validation), run.model.read_bytes()
    candidates = sorted(run.candidates.glob("episode_*.pt"))
    assert [c.name for c in candidates] == [f"episode_00000{k}.pt" for k in (2, 4, 6, 8)]

    scoring = ScoringWhileTraining(run.root, 6, 0.0, 1, stop_hopeless=True)
    for candidate in candidates:  # saved faster than they are scored: a backlog
        scoring.add(candidate)
    deadline = time.monotonic() + 240
    while len(scoring.scores) < len(candidates) and time.monotonic() < deadline:
        scoring.poll()
        time.sleep(0.05)
    scoring.close()
    assert not multiprocessing.active_children()
    # the first went at once; of the backlog the newest first
    assert list(scoring.scores) == ["episode_000002.pt", "episode_000008.pt", "episode_000006.pt", "episode_000004.pt"]

    run.validation.unlink()
    select_model(run, scored=scoring.scores)
    assert run.model.read_bytes() == chosen
    merged = pd.read_csv(run.validation)
    for name, score in scoring.scores.items():  # the selection took the worker's rows as they were
        row = merged[merged["episode"] == int(name[8:14])].iloc[0]
        assert {k: row[k] for k in score} == score
    # a candidate scored in full scores the same in the worker as after training
    full = ~after_training["stopped"] & ~merged["stopped"]
    assert full.any()
    assert merged[full].drop(columns="selected").equals(after_training[full].drop(columns="selected"))


def test_training_with_scoring_while_training_selects_the_same_model(agent_yaml, tmp_path):
    agent, env = load_agent_config(agent_yaml(training={"episodes": 8, "validation": VALIDATION}))
    plain = train(agent, env, tmp_path / "plain", progress=False)
    agent, env = load_agent_config(agent_yaml(training={"episodes": 8,
                                                        "validation": dict(VALIDATION, while_training=True)}))
    run = train(agent, env, tmp_path / "run", progress=False)
    assert not multiprocessing.active_children()  # the worker ended with training
    assert run.model.read_bytes() == plain.model.read_bytes()
    assert pd.read_csv(run.metrics).drop(columns="wall_time_s").equals(
        pd.read_csv(plain.metrics).drop(columns="wall_time_s"))


def test_closing_before_any_candidate_starts_nothing(tmp_path):
    scoring = ScoringWhileTraining(tmp_path, 6, 0.0, 1, stop_hopeless=True)
    scoring.poll()
    scoring.close()
    scoring.add(tmp_path / "episode_000002.pt")  # after close: ignored
    assert scoring.scores == {} and not multiprocessing.active_children()
