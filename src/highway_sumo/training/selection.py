"""Model selection on validation seeds (``training.validation``).

During training the greedy network is kept every ``every_episodes`` episodes as a candidate
(``RUN/candidates/episode_NNNNNN.pt``, the last network among them). Here each candidate drives
the same validation episodes (seeds 1.5e9 + k: neither training nor test seeds, see seeds.py);
candidates colliding in at most ``collision_rate_limit`` of the episodes rank first, by mean
normalised return (eq. 27, the paper's reward without the training-only shaping), then the others
by fewest collisions and return. ``model.pt`` becomes the first of that ranking, or with
``ensemble`` > 1 the mean of the first few's Q-values. With ``check_episodes``, the chosen model
then drives further validation seeds, not those it was chosen on, for an estimate free of the
choice's optimism (``model_validation.json``). The last network is kept as ``model_last.pt``,
every candidate's scores in ``validation.csv`` (reused by a later selection on as many episodes); a
selection with other settings than the run's writes them into its ``config.yaml``. With
``scenario_samples``, every candidate also drives that many samples of each of ``scenarios`` (the
validation sample indices of seeds.py), and those within the collision limit rank by fewest failed
samples before return. With ``workers`` > 1 the candidates are scored in that many processes
(spawned, each its own SUMO and one torch thread), with the same numbers as one. With
``stop_hopeless`` (the default) the candidates are scored latest first, and a candidate stops as soon
as it collided more often than the limit allows and than each of ``ensemble`` candidates already
scored in full: those all rank above it whatever its remaining episodes hold, so ``model.pt`` is the
network (or ensemble) that scoring every candidate in full would choose.
The test seeds never take part, so a held-out evaluation of the chosen model stays held out.
"""

from __future__ import annotations

import contextlib
import json
import math
import multiprocessing
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Iterator, Mapping

import pandas as pd
from tqdm import tqdm

from highway_sumo.agents.dqn import ensemble_actor_state
from highway_sumo.agents.torchrl_env import env_spaces
from highway_sumo.config import AgentConfig, EnvConfig, ValidationConfig
from highway_sumo import interrupts
from highway_sumo.env.actions import Policy
from highway_sumo.env.scenarios import load_scenarios, sample
from highway_sumo.errors import ArgumentError
from highway_sumo.files import atomic_write_bytes, atomic_write_text, write_json
from highway_sumo.rollout.episode import drive
from highway_sumo.rollout.pool import in_order, runs_here
from highway_sumo.rollout.samples import competent_baseline, play_sample
from highway_sumo.seeds import VALIDATION_SAMPLE_BASE, validation_seeds
from highway_sumo.training.greedy import greedy_policy
from highway_sumo.training.run_files import RunFolder, RunFolderError, atomic_torch_save


@dataclass(frozen=True)
class Selection:
    scores: pd.DataFrame  # one row per candidate (validation.csv); ``selected`` marks model.pt's networks
    episodes: list[int]  # the training episodes of model.pt's networks, best first
    check: dict | None  # model.pt on the further validation seeds (check_episodes), or None


def select_model(run: RunFolder, episodes: int | None = None, collision_rate_limit: float | None = None,
                 ensemble: int | None = None, check_episodes: int | None = None,
                 scenario_samples: int | None = None, scenarios: tuple[str, ...] | None = None,
                 workers: int | None = None, stop_hopeless: bool | None = None, progress: bool = False,
                 scored: Mapping[str, dict] | None = None) -> Selection:
    """Score every candidate of ``run`` on ``episodes`` validation seeds and make the best one within
    ``collision_rate_limit`` (the mean of the best ``ensemble``) ``model.pt``; every argument left
    None is the run's ``training.validation``. ``scored``: candidates already scored with these
    settings (training/scoring_while_training.py), by file name."""
    agent_config, env_config = run.read_config()
    validation = agent_config.training.validation
    given_episodes = episodes
    episodes = validation.episodes if episodes is None else episodes
    limit = validation.collision_rate_limit if collision_rate_limit is None else collision_rate_limit
    ensemble = validation.ensemble if ensemble is None else ensemble
    check_episodes = validation.check_episodes if check_episodes is None else check_episodes
    scenario_samples = validation.scenario_samples if scenario_samples is None else scenario_samples
    scenarios = validation.scenarios if scenarios is None else tuple(scenarios)
    workers = validation.workers if workers is None else workers
    stop_hopeless = validation.stop_hopeless if stop_hopeless is None else stop_hopeless
    if workers < 1:
        raise ArgumentError("workers", workers, "at least one process scores the candidates")
    if scenario_samples < 0 or (scenario_samples > 0 and not scenarios):
        raise ArgumentError("scenario_samples", scenario_samples, "at least 0, and above 0 only with scenarios "
                            "to drive (scenarios, or training.validation.scenarios of the run)")
    if not 0 <= limit <= 1:
        raise ArgumentError("collision_rate_limit", limit, "a share of the validation episodes, from 0 to 1")
    if scenario_samples > 0:
        load_scenarios(list(scenarios))  # a bad scenario file: named here, not as a worker's unpicklable error
    if episodes < 1 and given_episodes is None:
        raise RunFolderError(f"model selection needs at least one validation episode (training.validation.episodes "
                             f"of {run.config} is {episodes}; give episodes)")
    if episodes < 1:
        raise ArgumentError("episodes", episodes, "model selection needs at least one validation episode")
    if ensemble < 1:
        raise ArgumentError("ensemble", ensemble, "an ensemble has at least one network")
    if check_episodes < 0:
        raise ArgumentError("check_episodes", check_episodes, "a check drives at least zero episodes")
    candidates = sorted(run.candidates.glob("episode_*.pt"))
    if not candidates:
        raise RunFolderError(f"{run.candidates} holds no candidate networks: train with training.validation.episodes "
                             "above 0 to keep them")
    t0 = time.perf_counter()
    hopeless_above = hopeless_collisions(limit, episodes, stop_hopeless)
    scores = _candidate_scores(run, candidates, episodes, workers, progress, ensemble, hopeless_above, scored or {})
    scores = _scenario_scores(run, scores, candidates, scenarios, scenario_samples, workers, progress)
    chosen = ranked_candidates(scores, limit)[:ensemble]
    scores["selected"] = scores.index.isin(chosen)
    # the last candidate is the last network: kept whatever model.pt held before (a repeated selection)
    atomic_write_bytes(run.last_model, candidates[-1].read_bytes())
    if len(chosen) == 1:
        atomic_write_bytes(run.model, candidates[chosen[0]].read_bytes())
    else:
        _write_ensemble(run, agent_config, env_config, [candidates[i] for i in chosen])
    atomic_write_text(run.validation, scores.to_csv(index=False))
    check = None
    run.model_validation.unlink(missing_ok=True)  # a former model.pt's check
    if check_episodes:
        seeds = validation_seeds(episodes + check_episodes)[episodes:]  # none of those it was chosen on
        scored = _score(env_config, greedy_policy(run), seeds)
        check = {"validation_seeds": f"{seeds[0]}..{seeds[-1]}", **{k: v for k, v in scored.items() if k != "stopped"}}
        write_json(run.model_validation, check)
    selection = Selection(scores, [int(scores.loc[i, "episode"]) for i in chosen], check)
    used = validation.model_copy(update={"episodes": episodes, "collision_rate_limit": limit, "ensemble": ensemble,
                                         "check_episodes": check_episodes, "scenario_samples": scenario_samples,
                                         "scenarios": scenarios})  # workers: no bearing on model.pt
    _record(run, agent_config, env_config, selection, used, time.perf_counter() - t0)
    return selection


def _record(run: RunFolder, agent_config: AgentConfig, env_config: EnvConfig, selection: Selection,
            used: ValidationConfig, seconds: float) -> None:
    """A selection with other settings than the run's (``highway-sumo select ... --ensemble 3``) writes
    them into its config.yaml, so that the folder describes its model.pt; a finished run's
    train_summary.json gets the new choice and the time spent (every selection of the run added up)."""
    if agent_config.training.validation != used:
        training = agent_config.training.model_copy(update={"validation": used})
        run.write_config(agent_config.model_copy(update={"training": training}), env_config)
    if run.summary.exists():  # in training, select_model runs before the summary is written
        summary = json.loads(run.summary.read_text())
        summary.update(model_episodes=selection.episodes, model_validation=selection.check,
                       validation_time_s=summary.get("validation_time_s", 0.0) + seconds)
        write_json(run.summary, summary)


class HopelessBound:
    """Collisions above which a candidate is hopeless: the ensemble-th fewest of the candidates scored in full
    (inf until there are that many). One object per selection: the selecting process updates it as scores
    come in, and what scores a candidate reads it; across processes it wraps a shared
    ``multiprocessing.Value``, which a pool's workers receive at their start (the only way to share one)."""

    def __init__(self, shared=None):
        self._shared = shared  # a multiprocessing.Value, or None: this process's own
        self._value = math.inf

    @property
    def value(self) -> float:
        return self._shared.value if self._shared is not None else self._value

    def set(self, value: float) -> None:
        if self._shared is not None:
            self._shared.value = value
        else:
            self._value = value

    def update(self, in_full: list[int], ensemble: int) -> None:
        """From the collisions of the candidates scored in full so far."""
        self.set(fewest_collisions_bound(in_full, ensemble))

    @contextlib.contextmanager
    def shared(self, context) -> Iterator:
        """Its value in a ``multiprocessing.Value`` of ``context`` while the block runs (what a pool's workers
        are given): updates here reach them, and the last value stays this object's afterwards."""
        self._shared = context.Value("d", self._value)
        try:
            yield self._shared
        finally:
            self._value, self._shared = self._shared.value, None


def _score(env_config: EnvConfig, act: Policy, seeds: list[int], stop_above: float = math.inf,
           bound: HopelessBound | None = None) -> dict:
    """A policy's scores over the greedy episodes of ``seeds``; it stops once it has collided more often
    than both ``stop_above`` and ``bound`` (``stopped``: true, the scores of the episodes it drove)."""
    rows, collisions = [], 0
    with contextlib.closing(drive(env_config, act, seeds)) as episodes:
        for summary, _ in episodes:
            rows.append(summary)
            collisions += summary["collision"]
            if collisions > max(stop_above, bound.value if bound is not None else math.inf):
                break
    table = pd.DataFrame(rows)
    return {"validation_episodes": len(table), "collisions": int(table["collision"].sum()),
            "stranded": int(table["stranded"].sum()),  # a network's: ended at a lane's end off the route
            "normalised_return": float(table["normalised_return"].mean()),
            "distance": float(table["distance"].mean()), "lane_changes": float(table["lane_changes"].mean()),
            "stopped": len(table) < len(seeds)}


def hopeless_collisions(collision_rate_limit: float, episodes: int, stop_hopeless: bool) -> float:
    """Collisions above which a candidate can never be within the limit (inf: never stop one)."""
    return collision_rate_limit * episodes if stop_hopeless else math.inf


def fewest_collisions_bound(in_full: list[int], ensemble: int) -> float:
    """The ``ensemble``-th fewest collisions of the candidates scored in full (inf until there are that many):
    a candidate past it and past :func:`hopeless_collisions` ranks below all of them."""
    return sorted(in_full)[ensemble - 1] if len(in_full) >= ensemble else math.inf


_worker_bound: HopelessBound | None = None  # a pool worker's, set by its initializer (_start_worker) only


def random_traffic_score(root: Path, candidate: Path, episodes: int, hopeless_above: float,
                         bound: HopelessBound | None = None) -> dict:
    """One candidate on the first ``episodes`` validation seeds; it stops where it is hopeless (above
    ``hopeless_above`` collisions and ``bound``; in a pool worker, the bound its pool shares)."""
    run = RunFolder(root)
    _, env_config = run.read_config()
    return _score(env_config, greedy_policy(run, candidate), validation_seeds(episodes), hopeless_above,
                  bound if bound is not None else _worker_bound)


def _scenario_failures(root: Path, candidate: Path, scenarios: tuple[str, ...], samples: int) -> int:
    """How many of the validation samples of ``scenarios`` one candidate fails."""
    run = RunFolder(root)
    _, env_config = run.read_config()
    act = greedy_policy(run, candidate)
    concretes = [sample(s, VALIDATION_SAMPLE_BASE + k) for s in load_scenarios(list(scenarios)) for k in range(samples)]
    return sum(not play_sample(act, c, env_config, baseline=_baseline(c))["passed"] for c in concretes)


_baselines: dict[tuple[str, int], dict] = {}  # the competent driver's of each validation sample, in this process


def _baseline(concrete) -> dict:
    """The competent driver's measures on ``concrete``, played once per process (every candidate shares them)."""
    key = (concrete.name, concrete.index)
    if key not in _baselines:
        _baselines[key] = competent_baseline(concrete)
    return _baselines[key]


def _start_worker(shared) -> None:
    global _worker_bound
    interrupts.end_with_parent()  # a worker must not outlive a selection killed by SIGKILL
    _worker_bound = HopelessBound(shared)
    import torch
    torch.set_num_threads(1)  # the workers share the cores; a small network gains nothing from more


def _per_candidate(task, arguments: list[tuple], workers: int, bar: tqdm, per_candidate: int,
                   finished=None, bound: HopelessBound | None = None) -> list:
    """``task(*a)`` for each tuple of ``arguments`` in order, through rollout/pool.py: here (``task(*a, bound)``
    where a ``bound`` is given), or in ``workers`` spawned processes that share ``bound``'s value.
    ``finished(result)`` is told each result as it comes."""
    sizes = [per_candidate] * len(arguments)
    if runs_here(workers, len(arguments)):
        here = [a + (bound,) for a in arguments] if bound is not None else arguments
        return in_order(task, here, workers, bar, sizes, finished)
    context = multiprocessing.get_context("spawn")
    with (bound if bound is not None else HopelessBound()).shared(context) as shared:  # finished() updates it
        return in_order(task, arguments, workers, bar, sizes, finished, initializer=_start_worker, initargs=(shared,))


def _candidate_scores(run: RunFolder, candidates: list[Path], episodes: int, workers: int, progress: bool,
                      ensemble: int, hopeless_above: float, scored: Mapping[str, dict]) -> pd.DataFrame:
    """Each candidate's scores on the first ``episodes`` validation seeds, latest first, a hopeless one
    stopped (see the module docstring); those of ``validation.csv`` where it scored the same candidates
    on as many in full (a candidate's file never changes, SUMO is deterministic: driving them again
    gives the same numbers), and those of ``scored`` where it holds them."""
    numbers = [int(path.stem.split("_")[1]) for path in candidates]
    if run.validation.exists():
        saved = pd.read_csv(run.validation)
        if list(saved["episode"]) == numbers and saved["validation_episodes"].eq(episodes).all():
            return saved.drop(columns=["selected", "scenario_samples", "scenario_failures"], errors="ignore")
    in_full: list[int] = []
    bound = HopelessBound()

    def finished(score: dict) -> None:
        if not score["stopped"]:
            in_full.append(score["collisions"])
            bound.update(in_full, ensemble)

    by_candidate = {k: scored[path.name] for k, path in enumerate(candidates) if path.name in scored}
    latest_first = [k for k in range(len(candidates))[::-1] if k not in by_candidate]  # mostly the better first
    for score in by_candidate.values():
        finished(score)
    with tqdm(total=len(latest_first) * episodes, desc="validate candidates", unit="ep", disable=not progress,
              dynamic_ncols=True) as bar:
        scores = _per_candidate(random_traffic_score,
                                [(run.root, candidates[k], episodes, hopeless_above) for k in latest_first],
                                workers, bar, episodes, finished, bound)
    by_candidate.update(zip(latest_first, scores))
    return pd.DataFrame([{"episode": number, **by_candidate[k]} for k, number in enumerate(numbers)])


def _scenario_scores(run: RunFolder, scores: pd.DataFrame, candidates: list[Path], scenarios: tuple[str, ...],
                     samples: int, workers: int, progress: bool) -> pd.DataFrame:
    """``scores`` with each candidate's failed critical-scenario samples (``samples`` of each of
    ``scenarios``, from the validation sample indices), judged as ``highway-sumo scenarios`` judges
    them; those of ``validation.csv`` where it holds them for as many samples."""
    if samples == 0:
        return scores.assign(scenario_samples=0, scenario_failures=0)
    if run.validation.exists():
        saved = pd.read_csv(run.validation)
        if "scenario_samples" in saved and list(saved["episode"]) == list(scores["episode"]) and \
                saved["scenario_samples"].eq(samples * len(scenarios)).all():
            return scores.assign(scenario_samples=saved["scenario_samples"], scenario_failures=saved["scenario_failures"])
    per_candidate = samples * len(load_scenarios(list(scenarios)))
    with tqdm(total=len(candidates) * per_candidate, desc="validate candidates in scenarios", unit="ep",
              disable=not progress, dynamic_ncols=True) as bar:
        failures = _per_candidate(_scenario_failures, [(run.root, path, scenarios, samples) for path in candidates],
                                  workers, bar, per_candidate)
    return scores.assign(scenario_samples=per_candidate, scenario_failures=failures)


def _write_ensemble(run: RunFolder, agent_config: AgentConfig, env_config: EnvConfig, members: list[Path]) -> None:
    """model.pt as one network file whose actor averages the members' Q-values (greedy_policy reads it)."""
    states = [run.load(path) for path in members]
    shape = tuple(states[0]["observation_shape"])
    actor = ensemble_actor_state(agent_config, shape, env_spaces(env_config)[1], [s["actor"] for s in states])
    atomic_torch_save({"actor": actor, "members": len(states), "episodes": [s["episodes"] for s in states],
                       "observation_shape": list(shape)}, run.model)


def ranked_candidates(scores: pd.DataFrame, collision_rate_limit: float) -> list[int]:
    """The index of ``scores`` (columns collisions, validation_episodes, normalised_return, and optionally
    scenario_failures) best first: the candidates within the collision limit by fewest failed scenario
    samples and then return, then the others by fewest collisions and return."""
    safe = scores["collisions"] <= collision_rate_limit * scores["validation_episodes"] + 1e-9
    failures = scores["scenario_failures"] if "scenario_failures" in scores else pd.Series(0, index=scores.index)
    ranked = scores.assign(unsafe=~safe, rank_collisions=scores["collisions"].where(~safe, 0),
                           rank_failures=failures.where(safe, 0))
    ranked = ranked.sort_values(["unsafe", "rank_collisions", "rank_failures", "normalised_return"],
                                ascending=[True, True, True, False], kind="stable")
    return [int(i) for i in ranked.index]
