"""Model selection on validation seeds (``training.validation``).

During training the greedy network is kept every ``every_episodes`` episodes as a candidate
(``RUN/candidates/episode_NNNNNN.pt``, the last network among them). Here each candidate drives
the same validation episodes (seeds 1.5e9 + k: neither training nor test seeds, see seeds.py);
``model.pt`` becomes, of the candidates colliding in at most ``collision_rate_limit`` of the
episodes, the one with the highest mean normalised return (eq. 27, the paper's reward without the
training-only shaping); where none is that safe, the one with the fewest collisions, then the
highest return. The last network is kept as ``model_last.pt``, every candidate's scores in
``validation.csv``. The test seeds never take part, so a held-out evaluation of the chosen model
stays held out.
"""

from __future__ import annotations

import pandas as pd
from tqdm import tqdm

from highway_sumo.env.episode import run_episode
from highway_sumo.env.highway_env import HighwaySumoEnv
from highway_sumo.files import atomic_write_bytes, atomic_write_text
from highway_sumo.seeds import validation_seeds
from highway_sumo.training.greedy import greedy_policy
from highway_sumo.training.run_files import RunFolder, RunFolderError


def select_model(run: RunFolder, episodes: int | None = None, collision_rate_limit: float | None = None,
                 progress: bool = False) -> pd.DataFrame:
    """Score every candidate of ``run`` on ``episodes`` validation seeds, make the best one within
    ``collision_rate_limit`` ``model.pt`` (both default to the run's ``training.validation``);
    returns the scores."""
    agent_config, env_config = run.read_config()
    validation = agent_config.training.validation
    episodes = validation.episodes if episodes is None else episodes
    limit = validation.collision_rate_limit if collision_rate_limit is None else collision_rate_limit
    if not 0 <= limit <= 1:
        raise RunFolderError(f"--collision-rate-limit {limit}: a share of the validation episodes, from 0 to 1")
    if episodes < 1:
        raise RunFolderError(f"model selection needs at least one validation episode (training.validation.episodes "
                             f"of {run.config} is {episodes}; pass --episodes)")
    candidates = sorted(run.candidates.glob("episode_*.pt"))
    if not candidates:
        raise RunFolderError(f"{run.candidates} holds no candidate networks: train with training.validation.episodes "
                             "above 0 to keep them")
    seeds = validation_seeds(episodes)
    rows = []
    env = HighwaySumoEnv(env_config)
    try:
        bar = tqdm(total=len(candidates) * episodes, desc="validate candidates", unit="ep", disable=not progress,
                   dynamic_ncols=True)
        for path in candidates:
            act = greedy_policy(run, path)
            table = pd.DataFrame([run_episode(env, act, seed)[0] for seed in seeds])
            bar.update(episodes)
            rows.append({"episode": int(path.stem.split("_")[1]), "validation_episodes": episodes,
                         "collisions": int(table["collision"].sum()),
                         "normalised_return": float(table["normalised_return"].mean()),
                         "distance": float(table["distance"].mean()),
                         "lane_changes": float(table["lane_changes"].mean())})
        bar.close()
    finally:
        env.close()
    scores = pd.DataFrame(rows)
    best = best_candidate(scores, limit)
    scores["selected"] = scores.index == best
    # the last candidate is the last network: kept whatever model.pt held before (a repeated selection)
    atomic_write_bytes(run.last_model, candidates[-1].read_bytes())
    atomic_write_bytes(run.model, candidates[best].read_bytes())
    atomic_write_text(run.validation, scores.to_csv(index=False))
    return scores


def best_candidate(scores: pd.DataFrame, collision_rate_limit: float) -> int:
    """The index of the chosen row of ``scores`` (columns collisions, validation_episodes,
    normalised_return): the highest return within the collision limit, else the fewest collisions."""
    safe = scores[scores["collisions"] <= collision_rate_limit * scores["validation_episodes"] + 1e-9]
    if len(safe):
        return int(safe["normalised_return"].idxmax())
    return int(scores.sort_values(["collisions", "normalised_return"], ascending=[True, False], kind="stable").index[0])


def chosen_episode(scores: pd.DataFrame) -> int:
    """The training episode whose network ``select_model`` made ``model.pt``."""
    return int(scores.loc[scores["selected"], "episode"].iloc[0])
