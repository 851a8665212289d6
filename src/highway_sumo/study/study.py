"""The study end to end: train every method for every seed, evaluate them and the reference
model on the same held-out seeds (the paper scenario and the adaptability scenario), then draw
the paper's figures, Table I and a report.

Independent runs go to a process pool on this machine (``concurrent.futures``), or to a Ray
cluster with ``ray_address``. Every job first looks at its output: a finished run or evaluation
is reused, a run with a checkpoint resumes, so an interrupted experiment started again picks up
where it stopped.

Folder layout under ``out``::

    runs/{method}_seed{s}/              training run folders (metrics.csv, checkpoint.pt, ...)
    runs/{method}_seed{s}/eval_{scenario}/   greedy evaluations
    reference/eval_{scenario}/          the reference model on the same seeds
    reference/curve_seed{s}.csv         the reference on the training seeds (for Fig. 5-7)
    fcd/                                FCD of the episodes shown in Fig. 12 and 13
    figures/*.png, table1.csv, test_results.csv, report.md
"""

from __future__ import annotations

import concurrent.futures
import json
import multiprocessing
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

import pandas as pd
from tqdm import tqdm

from highway_sumo import interrupts
from highway_sumo.config import (
    AGENT_VIEW_KEYS, TRAINING_ONLY_KEYS, AgentConfig, EnvConfig, ExperimentConfig, make_config, road_and_traffic_of,
)
from highway_sumo.evaluation.evaluate import TEST_SETS
from highway_sumo.files import atomic_write_text
from highway_sumo.rollout.pool import connect_ray
from highway_sumo.training.run_files import RunFolder, RunFolderError


# ------------------------------------------------------------------------------------- jobs
# Module-level functions with plain arguments: they run in other processes or on Ray workers.

def train_job(agent_data: dict, env_data: dict, out: str) -> str:
    from highway_sumo.training.train import train

    agent, env = AgentConfig.model_validate(agent_data), EnvConfig.model_validate(env_data)
    run = RunFolder(out)
    if run.state in ("checkpointed", "finished") and not run.holds_run_of(agent, env):
        raise RunFolderError(f"{out} holds a run of another configuration than this experiment's {agent.name}: "
                             "move it away, or give the experiment another --out")
    if run.state == "finished" and json.loads(run.summary.read_text())["episodes"] >= agent.training.episodes:
        return f"{out}: reused"
    resume = run.state in ("checkpointed", "finished")  # a run killed before its first checkpoint starts again
    train(agent, env, out, resume=resume, progress=False)
    return f"{out}: {'resumed' if resume else 'trained'}"


def evaluate_job(policy: str, out: str, episodes: int, env_data: dict | None, overrides: dict,
                 seeds: list[int] | None = None, fcd_dir: str | None = None) -> str:
    from highway_sumo.evaluation.evaluate import evaluate, evaluation_done

    if evaluation_done(out):
        return f"{out}: reused"
    env = EnvConfig.model_validate(env_data) if env_data is not None else None
    evaluate(policy, episodes=None if seeds is not None else episodes, seeds=seeds, out_dir=out, env_config=env,
             env_overrides=overrides, fcd_dir=fcd_dir)
    return f"{out}: evaluated"


def reference_curve_job(env_data: dict, run_seed: int, episodes: int, out: str) -> str:
    """The reference model on the training seed stream of ``run_seed`` (one row per episode)."""
    from highway_sumo.agents.reference import fixed_policy
    from highway_sumo.rollout.episode import drive
    from highway_sumo.seeds import training_seed

    if Path(out).exists():
        return f"{out}: reused"
    act, overrides = fixed_policy("reference", 0)
    seeds = [training_seed(run_seed, 0, 1, k) for k in range(episodes)]
    # first in zip: run out, it closes its simulation
    played = drive(EnvConfig.model_validate(env_data), act, seeds, overrides=overrides)
    rows = [{"episode": k + 1, "seed": seed, **summary} for k, ((summary, _), seed) in enumerate(zip(played, seeds))]
    atomic_write_text(Path(out), pd.DataFrame(rows).to_csv(index=False))
    return f"{out}: ran"


# ------------------------------------------------------------------------------------- runners
def _stage_bar(stage: str, jobs: int) -> tqdm:
    """One bar per stage of the study, advanced as its jobs finish (a training job takes minutes)."""
    return tqdm(total=jobs, desc=stage, unit="job", dynamic_ncols=True)


class LocalRunner:
    """A pool of spawned processes (each job may start its own environment workers)."""

    def __init__(self, jobs: int):
        # a job process ends with the study (SIGKILL at its parent's death), as a rollout worker does
        self.pool = concurrent.futures.ProcessPoolExecutor(jobs, mp_context=multiprocessing.get_context("spawn"),
                                                           initializer=interrupts.end_with_parent)

    def run(self, calls: list[tuple[Callable, tuple]], stage: str) -> list[str]:
        """Every call's result line, in the order they finish."""
        futures = [self.pool.submit(fn, *args) for fn, args in calls]
        with _stage_bar(stage, len(futures)) as bar:
            lines = []
            for future in concurrent.futures.as_completed(futures):
                lines.append(future.result())
                bar.update(1)
        return lines

    def close(self) -> None:
        self.pool.shutdown()


class RayRunner:
    """The same jobs as Ray tasks, on the cluster at ``address`` (``auto``, or ``local`` to start one)."""

    def __init__(self, address: str, jobs: int):
        self.ray = connect_ray(address, jobs)
        self._remote: dict[Callable, Any] = {}

    def run(self, calls: list[tuple[Callable, tuple]], stage: str) -> list[str]:
        pending = []
        for fn, args in calls:
            remote = self._remote.setdefault(fn, self.ray.remote(num_cpus=1)(fn))
            pending.append(remote.remote(*args))
        lines = []
        with _stage_bar(stage, len(pending)) as bar:
            while pending:
                done, pending = self.ray.wait(pending, num_returns=1)
                lines += self.ray.get(done)
                bar.update(len(done))
        return lines

    def close(self) -> None:
        pass  # the cluster belongs to whoever started it; a local one ends with this process


# ------------------------------------------------------------------------------------- plan
@dataclass
class StudyPlan:
    experiment: ExperimentConfig
    methods: dict[str, tuple[AgentConfig, EnvConfig]]
    out: Path
    quick: bool
    seeds: tuple[int, ...] = field(init=False)
    test_episodes: int = field(init=False)
    env: EnvConfig = field(init=False)  # the scenario every method and the reference drive in
    method_envs: dict[str, EnvConfig] = field(init=False)  # the same scenario, each method's observation

    def __post_init__(self) -> None:
        q = self.experiment.quick
        self.seeds = q.seeds if self.quick else self.experiment.seeds
        self.test_episodes = q.test_episodes if self.quick else self.experiment.test_episodes
        envs = {name: self._quick(env) for name, (_, env) in self.methods.items()}
        first = next(iter(envs.values()))
        differ = [name for name, env in envs.items() if road_and_traffic_of(env) != road_and_traffic_of(first)]
        if differ:
            raise ValueError(f"method {differ[0]} drives in another scenario than {next(iter(envs))}: the methods of "
                             f"an experiment may differ in {', '.join(AGENT_VIEW_KEYS + TRAINING_ONLY_KEYS)} only")
        self.method_envs = envs
        self.env = first  # the scenario; the reference drives in it

    def _quick(self, env: EnvConfig) -> EnvConfig:
        if not self.quick:
            return env
        return make_config(env.model_dump(mode="json"), **{"simulation.episode_s": self.experiment.quick.episode_s})

    def agent(self, method: str, seed: int) -> AgentConfig:
        agent = self.methods[method][0]
        training = agent.training.model_copy(update={"seed": seed})
        if self.quick:
            validation = training.validation  # a model selection, if on, scaled down alike
            if validation.episodes:
                quick_episodes = self.experiment.quick.test_episodes
                validation = validation.model_copy(update={
                    "episodes": quick_episodes, "every_episodes": 5,
                    "check_episodes": min(validation.check_episodes, quick_episodes)})
            training = training.model_copy(update={"episodes": self.experiment.quick.episodes,
                                                   "checkpoint_every_episodes": 5, "validation": validation})
        return agent.model_copy(update={"name": method, "training": training})

    def run_dir(self, method: str, seed: int) -> Path:
        return self.out / "runs" / f"{method}_seed{seed}"

    def eval_dir(self, method: str, seed: int | None, scenario: str) -> Path:
        base = self.out / "reference" if method == "reference" else self.run_dir(method, seed)
        return base / f"eval_{scenario}"

    def overrides(self, scenario: str) -> dict:
        return self.experiment.adaptability if scenario == "adaptability" else {}

    @property
    def episodes(self) -> int:
        return next(iter(self.agent(m, 0).training.episodes for m in self.methods))


def run_experiment(experiment: ExperimentConfig, methods: dict[str, tuple[AgentConfig, EnvConfig]],
                   out: str | Path, quick: bool = False, ray_address: str | None = None,
                   log: Callable[[str], None] = print) -> Path:
    from highway_sumo.analysis.report import write_figures_and_report

    plan = StudyPlan(experiment, methods, Path(out), quick)
    plan.out.mkdir(parents=True, exist_ok=True)
    atomic_write_text(plan.out / "experiment.yaml", _describe(plan))
    runner = RayRunner(ray_address, experiment.parallel_jobs) if ray_address else LocalRunner(experiment.parallel_jobs)
    env_data = plan.env.model_dump(mode="json")
    try:
        # 1. training runs, the reference on the training seeds, the reference on the test seeds
        calls: list[tuple[Callable, tuple]] = [
            (train_job, (plan.agent(m, s).model_dump(mode="json"), plan.method_envs[m].model_dump(mode="json"),
                         str(plan.run_dir(m, s))))
            for s in plan.seeds for m in plan.methods  # seed-major: every method has a first run early
        ]
        reference_episodes = min(plan.episodes, experiment.reference_curve_episodes)
        calls += [(reference_curve_job, (env_data, s, reference_episodes, str(plan.out / "reference" / f"curve_seed{s}.csv")))
                  for s in plan.seeds]
        calls += [(evaluate_job, ("reference", str(plan.eval_dir("reference", None, sc)), plan.test_episodes, env_data,
                                  plan.overrides(sc))) for sc in TEST_SETS]
        for line in runner.run(calls, "1/3 train and reference"):
            log(line)
        # 2. greedy evaluations of every run, in both scenarios
        calls = [(evaluate_job, (str(plan.run_dir(m, s)), str(plan.eval_dir(m, s, sc)), plan.test_episodes, None,
                                 plan.overrides(sc)))
                 for m in plan.methods for s in plan.seeds for sc in TEST_SETS]
        for line in runner.run(calls, "2/3 evaluate"):
            log(line)
        # 3. FCD of the episodes of Fig. 12 (long car following) and Fig. 13 (a collision)
        calls = [(evaluate_job, (policy, str(plan.out / "fcd" / label), plan.test_episodes, env_data, {}, [seed],
                                 str(plan.out / "fcd" / label)))
                 for label, (policy, seed) in _featured_episodes(plan).items()]
        for line in runner.run(calls, "3/3 featured FCD"):
            log(line)
    finally:
        runner.close()
    # 4. figures, Table I, report (here: they only read the files above)
    return write_figures_and_report(plan)


def _featured_episodes(plan: StudyPlan) -> dict[str, tuple[str, int]]:
    """Fig. 12: the slowest collision-free test episode; Fig. 13: a test episode that ends in a collision
    (the last method listed first, the reference last)."""
    candidates = [(m, str(plan.run_dir(m, plan.seeds[0])), plan.eval_dir(m, plan.seeds[0], "paper"))
                  for m in reversed(list(plan.methods))] + [("reference", "reference",
                                                             plan.eval_dir("reference", None, "paper"))]
    featured: dict[str, tuple[str, int]] = {}
    for _, policy, folder in candidates:
        episodes = pd.read_csv(folder / "episodes.csv")
        safe, crashed = episodes[~episodes["collision"]], episodes[episodes["collision"]]
        if "car_following" not in featured and len(safe):
            featured["car_following"] = (policy, int(safe.sort_values("mean_speed").iloc[0]["seed"]))
        if "collision" not in featured and len(crashed):
            featured["collision"] = (policy, int(crashed.iloc[0]["seed"]))
    return featured


def _describe(plan: StudyPlan) -> str:
    import yaml

    return yaml.safe_dump({
        "experiment": plan.experiment.model_dump(mode="json"), "quick": plan.quick, "seeds": list(plan.seeds),
        "test_episodes": plan.test_episodes, "episodes": plan.episodes,
        "env": plan.env.model_dump(mode="json"),
    }, sort_keys=False)
