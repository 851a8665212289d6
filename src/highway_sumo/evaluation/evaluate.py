"""Greedy evaluation of a trained run, or of the reference model, on held-out test seeds.

Test seeds are the held-out ones of seeds.py (>= 1e9, disjoint from every training seed); the
reference model and every trained policy see the same seeds, hence the very same initial traffic.

Writes into the output folder: ``episodes.csv`` (one row per episode), ``actions.csv`` (every
step: the paper's Fig. 8), ``summary.csv`` (mean and 95% interval per metric: Wilson for the
collision rate, bootstrap otherwise; see evaluation/statistics.py) and ``evaluation.json`` (the
test time of Table I), plus FCD per episode on request.
"""

from __future__ import annotations

import json
import logging
import re
import time
from dataclasses import replace
from functools import partial
from pathlib import Path
from typing import Sequence

import pandas as pd
from tqdm import tqdm

from highway_sumo.agents.reference import check_fits
from highway_sumo.config import (
    AGENT_VIEW_KEYS, EnvConfig, config_path, config_value, load_config, load_yaml, make_config, with_agent_view,
)
from highway_sumo.config.task import TaskConfig, load_task, task_env
from highway_sumo.env.actions import Policy
from highway_sumo.env.controlled_share import check_share_driver
from highway_sumo.env.metrics import SUMMARISED
from highway_sumo.errors import ArgumentError, ConfigError
from highway_sumo.evaluation.ledger import DEFAULT_LEDGER, record
from highway_sumo.evaluation.ledger import check as check_ledger
from highway_sumo.evaluation.policy import PolicySpec, load_policy, policy_act
from highway_sumo.evaluation.statistics import summarise
from highway_sumo.files import atomic_write_many, ensure_writable, exclusive_folder
from highway_sumo.machine import machine_description
from highway_sumo.rollout import runner
from highway_sumo.rollout.episode_judge import BASELINE_MEASURES, baseline_of, judge_episode, reference_baselines
from highway_sumo.rollout.pool import check_workers
from highway_sumo.seeds import held_out_seeds
from highway_sumo.sim.episode_files import remove_partials

log = logging.getLogger(__name__)

SUMMARY_METRICS = SUMMARISED  # the episode metrics of env/metrics.py that summary.csv gives with intervals
REFERENCE = "reference"  # the reference model's name, as a policy and in a study's tables
# The test scenarios of a study: the paper's, on held-out seeds, and the denser, slower one beyond it.
TEST_SETS = ("paper", "adaptability")  # a study's test sets: its own road and traffic, and Fig. 13's


def _agent_view(config: EnvConfig) -> tuple:
    return tuple(config_value(config, key) for key in AGENT_VIEW_KEYS)


def _same_agent_view(trained_in: EnvConfig, other: EnvConfig | str | Path) -> EnvConfig:
    """Another scenario for a trained policy: the scenario of ``other``, with the observation and the
    controller (speed grid, safety checks) of the run (a policy cannot see or act otherwise).
    ``other`` setting either to something else is an error that names the key."""
    source = str(other) if not isinstance(other, EnvConfig) else "the given env config"
    data = other.model_dump(mode="json") if isinstance(other, EnvConfig) else load_yaml(config_path(other, "env"))
    scenario = make_config(data, source=source)
    default = EnvConfig()
    for key in AGENT_VIEW_KEYS:
        given, run_value = config_value(scenario, key), config_value(trained_in, key)
        if given != config_value(default, key) and given != run_value:
            raise ConfigError(f"{source}: {key} differs from the trained policy's ({run_value}); a policy "
                              "can only be evaluated with the observation and controller it was trained with")
    return with_agent_view(scenario, trained_in)


def evaluate(policy: str | Path | PolicySpec, episodes: int | None = None, seeds: Sequence[int] | None = None,
             fcd_dir: str | Path | None = None, out_dir: str | Path | None = None,
             env_config: EnvConfig | str | Path | None = None, env_overrides: dict | None = None,
             fcd_format: str = "xml", progress: bool = False, model: str | None = None, confirmatory: bool = False,
             ledger: str | Path = DEFAULT_LEDGER, workers: int = 1,
             task: str | Path | None = None, judge_baselines: Sequence[dict] | None = None
             ) -> tuple[pd.DataFrame, Path]:
    """``policy``: a run folder, or a fixed policy by name (``reference``, ``idle``, ``random``; see
    evaluation/policy.py). A fixed policy drives in ``env_config`` (default the paper scenario); a run
    drives in its own scenario, or in ``env_config`` with its own observation and speed grid.
    ``env_overrides`` change the scenario (e.g. the denser test); ``model`` names the run's network
    file (default model.pt). With ``confirmatory`` the seeds come from the confirmatory range (seeds.py),
    the tables go to ``evaluation_confirmatory`` by default, and the evaluation is recorded in
    ``ledger``. ``workers`` processes drive the episodes (the same tables with any number). On a benchmark
    ``task`` (config/task.py) the task brings the road, traffic, episode length and seeds (its development
    seeds, or with ``confirmatory`` its confirmatory ones), and every episode's row carries the task's
    ``progress`` and the random-traffic judge's verdict (``passed``, ``reasons``; rollout/episode_judge.py),
    judged against the reference's episode of each seed: played here, or ``judge_baselines`` (one per seed,
    :func:`judge_baselines_of` the reference's episodes.csv on the task). Returns the summary and the folder."""
    label = _scenario_label(env_config, env_overrides)  # of the scenario asked for, before it is resolved
    spec = PolicySpec.parse(policy, model)
    task_config = None
    if task is not None:
        if env_config is not None:
            raise ArgumentError("config", env_config, "a task brings its own road and traffic: give --task or --config")
        task_config = load_task(task)
        env_config = task_env(task_config)
        label = f"_task_{task_config.name}" + label
        if spec.fixed is not None:  # tuned_reference and frontier drive with the task's own parameters
            spec = replace(spec, task=str(task))
        if seeds is None:
            seeds = (task_config.seeds.confirmatory_seeds()[:episodes] if confirmatory
                     else task_config.seeds.development_seeds(episodes))
            episodes = len(seeds)
    check_workers(workers)
    loaded = load_policy(spec, act=workers == 1)  # workers load the network themselves: no torch import here
    trained_in = loaded.env_config
    if trained_in is None:
        env_config = env_config if isinstance(env_config, EnvConfig) else load_config(env_config)
    else:
        env_config = trained_in if env_config is None else _same_agent_view(trained_in, env_config)
    if env_overrides:
        env_config = make_config(env_config.model_dump(mode="json"), **env_overrides)
        if trained_in is not None and _agent_view(env_config) != _agent_view(trained_in):
            raise ConfigError(f"the overrides change {' or '.join(AGENT_VIEW_KEYS)}: a policy can only be evaluated "
                              "with the observation and controller it was trained with")
    check_share_driver(spec, env_config)
    if spec.fixed is not None:
        check_fits(spec.fixed, env_config.road.network)
    if episodes is not None and episodes < 1:
        raise ArgumentError("episodes", episodes, "evaluate at least one episode")
    if episodes is not None and seeds is not None and episodes != len(seeds):
        raise ArgumentError("episodes", episodes, f"disagrees with the {len(seeds)} seeds given: the seeds "
                            "alone say which episodes to run")
    if fcd_dir is not None:
        ensure_writable(Path(fcd_dir))  # a file where the folder goes: now, not after the first episode
    check_workers(workers)
    seed_list = held_out_seeds(loaded.default_episodes if episodes is None else episodes, seeds, confirmatory)
    if confirmatory:
        ledger = check_ledger(ledger)  # a look that cannot be recorded is not taken
    out = Path(out_dir) if out_dir else loaded.default_out
    if not out_dir:  # each scenario (and network file) its own default folder: none replaces another's tables
        network = "" if spec.run is None or spec.model == "model.pt" else "_" + Path(spec.model).stem
        out = out.with_name(out.name + network + label + ("_confirmatory" if confirmatory else ""))
    if (out / "episodes.csv").exists():
        log.warning("replacing the evaluation tables in %s", out)
    fcd = None if fcd_dir is None else Path(fcd_dir) / f"fcd_{{seed}}.{fcd_format}"
    # Checked writable and locked before the episodes (not after): a second evaluate into the same
    # folder fails at once instead of interleaving its tables with ours.
    with exclusive_folder(out, "evaluating"):
        if fcd_dir is not None:  # under the lock: a refused second evaluate leaves the first one's FCDs alone
            _clear_fcd_folder(Path(fcd_dir))
        try:
            summary, files = _evaluate_into(out, loaded.name, spec, loaded.act, env_config, loaded.env_overrides,
                                            seed_list, fcd, progress, workers, task_config, judge_baselines)
        except BaseException:
            if fcd_dir is not None:  # an interrupt or an error: no episode's partial FCD is left behind
                remove_partials(Path(fcd_dir), "fcd_*")
            raise
        if confirmatory:  # recorded first: the tables are written only for a look the ledger holds
            means = summary.set_index("metric")["mean"]
            judged = "" if task_config is None else (f", progress {means['progress']:.1f} {task_config.progress_unit}, "
                                                     f"judge passed {means['passed']:.0%}")
            record(ledger, spec, "evaluate" + ("" if task_config is None else f" --task {task_config.name}"),
                   seed_list[0], seed_list[-1], len(seed_list),
                   f"collisions {round(means['collision'] * len(seed_list))}/{len(seed_list)}, distance "
                   f"{means['distance']:.0f} m, normalised return {means['normalised_return']:.1f}" + judged)
        atomic_write_many(files)  # all four or none (a full disk), never a mix of this evaluation's and an older one's
    return summary, out


def _clear_fcd_folder(folder: Path) -> None:
    """An FCD folder as a new evaluation finds it: the partial files of a killed one removed, and the FCDs of an
    earlier one too, so that the folder holds this evaluation's episodes only (said in one line)."""
    stale = remove_partials(folder, "fcd_*") + [p for p in sorted(folder.glob("fcd_*"))
                                                 if p.is_file() and p.suffix in (".xml", ".csv", ".parquet")]
    for path in stale:
        path.unlink(missing_ok=True)
    if stale:
        log.warning("removed %d FCD files of an earlier evaluation from %s", len(stale), folder)


def judge_baselines_of(reference_episodes: pd.DataFrame, seeds: Sequence[int]) -> list[dict]:
    """What the judge reads of the reference's episode of each of ``seeds``, from its episodes.csv on the task."""
    table = reference_episodes.set_index("seed")
    missing = [s for s in seeds if s not in table.index]
    if missing:
        raise ArgumentError("seeds", missing[0], "the reference's episodes do not hold this seed")
    return [{key: float(table.loc[s, key]) for key in ("progress", *BASELINE_MEASURES)} for s in seeds]


def evaluation_done(out_dir: str | Path) -> bool:
    """Whether ``out_dir`` holds a whole evaluation: its four tables are written together, all or none, so
    ``evaluation.json`` marks them."""
    return (Path(out_dir) / "evaluation.json").exists()


def evaluated_episodes(policy: str | Path | PolicySpec, out_dir: str | Path, **evaluate_args) -> pd.DataFrame:
    """``episodes.csv`` of ``policy`` in ``out_dir``: an earlier evaluation's where it is done there, else
    evaluated now (``evaluate_args``: those of :func:`evaluate`)."""
    if not evaluation_done(out_dir):
        evaluate(policy, out_dir=out_dir, **evaluate_args)
    return pd.read_csv(Path(out_dir) / "episodes.csv")


def _scenario_label(env_config: EnvConfig | str | Path | None, overrides: dict | None) -> str:
    """``""`` for the policy's own scenario; else ``_dense``, ``_traffic.density=1.5`` ...: a folder name."""
    parts = []
    if isinstance(env_config, EnvConfig):
        parts.append("config")
    elif env_config is not None:
        parts.append(Path(env_config).stem)
    parts += [f"{key}={value}" for key, value in (overrides or {}).items()]
    label = "_".join(parts)
    return "_" + re.sub(r"[^\w.=+-]+", "-", label)[:120] if label else ""


def _evaluate_into(out: Path, name: str, spec: PolicySpec, act: Policy, env_config: EnvConfig, overrides: dict,
                   seed_list: Sequence[int], fcd: Path | None, progress: bool,
                   workers: int = 1, task: TaskConfig | None = None,
                   judge_baselines: Sequence[dict] | None = None) -> tuple[pd.DataFrame, dict]:
    """The episodes of ``seed_list`` (in ``workers`` processes): the summary, and the four tables of the
    module docstring for ``out``; on a ``task``, each episode judged."""
    rows, steps = [], []
    t0 = time.perf_counter()
    with tqdm(total=len(seed_list), desc=f"evaluate {name}" + (f" on {task.name}" if task else ""), unit="ep",
              disable=not progress, dynamic_ncols=True) as bar:
        played = runner.episodes(partial(policy_act, spec), env_config, overrides, seed_list, fcd, workers, bar, act,
                                 measure_safety=task is not None)
    period = env_config.simulation.policy_period_s
    baselines = [None] * len(seed_list)
    if task is not None:  # the judge reads the traffic behind against the reference's episode of each seed
        if judge_baselines is not None:
            if len(judge_baselines) != len(seed_list):
                raise ArgumentError("judge_baselines", len(judge_baselines), f"one a seed: {len(seed_list)} seeds")
            baselines = list(judge_baselines)
        elif spec.fixed == "reference":
            baselines = [baseline_of(task, summary, infos, period) for summary, infos in played]
        else:
            with tqdm(total=len(seed_list), desc=f"the reference's baseline on {task.name}", unit="ep",
                      disable=not progress, dynamic_ncols=True) as bar:
                baselines = reference_baselines(task, env_config, seed_list, workers, bar)
    for k, (seed, (summary, infos), baseline) in enumerate(zip(seed_list, played, baselines)):
        judged = {} if task is None else {"task": task.name, **judge_episode(task, summary, infos, period, baseline)}
        rows.append({"policy": name, "episode": k + 1, "seed": seed, **summary, **judged})
        steps += [{"episode": k + 1, "seed": seed, "step": i, "action": info["action"], "speed": info["speed"],
                   "lane": info["lane"], "distance": info["distance"], "collision": info["collision"],
                   "time_headway_s": info["time_headway_s"]}
                  for i, info in enumerate(infos[1:], start=1)]
    test_time = time.perf_counter() - t0

    table = pd.DataFrame(rows)
    share = env_config.traffic.controlled_share
    summary = summarise([table], SUMMARY_METRICS + ([] if task is None else ["progress", "passed"])
                        + (["controlled_cars"] if share else []))
    about = {"policy": name, "network": spec.fixed or str(spec.sb3 or spec.run / spec.model),
             "road": env_config.road.network,
             "controlled_share": share,  # of the main road's cars, driven by the policy too (controlled_cars)
             "task": None if task is None else task.name,
             "episodes": len(seed_list),
             "seeds": [seed_list[0], seed_list[-1]], "test_time_s": test_time,
             "test_time_per_episode_s": test_time / len(seed_list), "workers": workers,
             "machine": machine_description()}
    return summary, {
        out / "episodes.csv": table.to_csv(index=False).encode(),
        out / "actions.csv": pd.DataFrame(steps).to_csv(index=False).encode(),
        out / "summary.csv": summary.to_csv(index=False).encode(),
        out / "evaluation.json": (json.dumps(about, indent=2, default=str) + "\n").encode(),
    }
