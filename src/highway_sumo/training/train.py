"""Headless DQN / dueling DQN training with torchrl.

The environment runs in this process, or with several workers in worker processes (torchrl
ParallelEnv, one SUMO each); the collector gathers ``frames_per_batch`` frames with the
epsilon-greedy policy, they go to the replay buffer, and ``updates_per_frame`` gradient steps
follow per frame collected (``training.collection: async``: the collector runs in a process of its
own meanwhile, and receives the new weights after each batch's updates). Each finished episode
appends one row to ``metrics.csv``; a checkpoint (networks, optimiser, epsilon, replay buffer,
seed positions) is written every ``checkpoint_every_episodes`` and at the end, and ``--resume``
continues from it. With ``training.validation``, candidate networks are kept on the way and the
best on validation seeds becomes ``model.pt`` at the end (training/selection.py).
"""

from __future__ import annotations

import contextlib
import functools
import logging
import time
from collections import deque
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

import numpy as np
import torch
from tqdm import tqdm

from highway_sumo import interrupts
from highway_sumo.agents.dqn import DqnAgent, build_dqn, to_device
from highway_sumo.agents.torchrl_env import env_spaces, make_training_env
from highway_sumo.config import AgentConfig, EnvConfig
from highway_sumo.env.controlled_share import refuse_controlled_share
from highway_sumo.errors import ConfigError
from highway_sumo.files import WriteError, write_json
from highway_sumo.machine import machine_description, torch_device
from highway_sumo.seeds import training_episode_index
from highway_sumo.training.collector_start import forked, start_within
from highway_sumo.training.episode_rows import METRIC_COLUMNS, EpisodeTracker
from highway_sumo.training.run_files import (
    MetricsFile, RunFolder, RunFolderError, atomic_torch_save, read_metrics,
)
from highway_sumo.training.scoring_while_training import ScoringWhileTraining
from highway_sumo.training.selection import select_model
from highway_sumo.training.train_logs import TrainingLoggers

log = logging.getLogger(__name__)

def make_training_envs(env_data: dict, run_seed: int, workers: int, start_index: list[int],
                       scenario_mix: dict | None = None, controlled_vehicles: int = 1):
    """The training environments: one in this process, or a ParallelEnv of ``workers`` processes
    (libsumo allows one simulation per process). Module-level, so that a collector process can
    build them from a pickled partial."""
    from torchrl.envs import ParallelEnv

    factories = [functools.partial(make_training_env, env_data, run_seed, w, workers, start_index[w], scenario_mix,
                                   controlled_vehicles) for w in range(workers)]
    return factories[0]() if workers == 1 else ParallelEnv(workers, factories)


def make_collector(agent: DqnAgent, env_config: EnvConfig, agent_config: AgentConfig, start_index: list[int]):
    """torchrl's collector of the exploring policy, and the env it owns here (None when a collector
    process owns it: ``training.collection: async``)."""
    from torchrl.collectors import Collector

    tr = agent_config.training
    batch = tr.workers * tr.controlled_vehicles  # a frame from each worker's every agent per step
    frames = max(tr.frames_per_batch, batch) // batch * batch
    make_envs = functools.partial(make_training_envs, env_config.model_dump(mode="json"), tr.seed, tr.workers,
                                  list(start_index), tr.scenario_mix.model_dump(mode="json"), tr.controlled_vehicles)
    device = agent.loss_device
    # The environments run on the CPU; a policy on a GPU gets and returns its data through the collector.
    devices = {} if device.type == "cpu" else {"policy_device": device, "env_device": "cpu", "storing_device": "cpu"}
    if tr.collection == "async":
        # One collector process steps every environment while this process learns; it receives
        # the policy's weights (and epsilon, a buffer of the policy) at update_policy_weights_().
        # Forked rather than spawned (torchrl's default) where the networks are on the CPU: the process
        # starts with this one's modules instead of importing torch, torchrl and highway_sumo again
        # (~8 s on a 2-core box); this process runs no SUMO to inherit. A process that uses CUDA cannot fork.
        with forked() if device.type == "cpu" else contextlib.nullcontext():
            collector = start_within(
                lambda: Collector([make_envs], agent.explore, num_collectors=1, sync=False,
                                  frames_per_batch=frames, total_frames=-1, **devices),
                tr.collector_start_timeout_s, shutdown=lambda c: c.shutdown())
        return collector, None
    # In this process, one worker needs no pipes: about 1.8x the frames/s of a one-worker ParallelEnv.
    env = make_envs()
    collector = Collector(env, agent.explore, frames_per_batch=frames, total_frames=-1,
                          auto_register_policy_transforms=False, **devices)
    return collector, env


def save_model(path: Path, agent: DqnAgent, env_config: EnvConfig, episodes: int) -> None:
    actor = to_device(agent.actor.state_dict(), torch.device("cpu"))  # loadable without a GPU
    atomic_torch_save({"actor": actor, "episodes": episodes,
                       "observation_shape": list(env_spaces(env_config)[0])}, path)


def train(agent_config: AgentConfig, env_config: EnvConfig, out_dir: str | Path, resume: bool = False,
          progress: bool = True, overwrite: bool = False, started: Callable[[], None] | None = None) -> RunFolder:
    """Train until ``agent_config.training.episodes`` episodes have finished; returns the run folder.

    The folder is locked while training (a second process fails at once). A plain start refuses a
    folder holding a checkpointed or finished run (``resume`` continues it, ``overwrite`` starts
    again); a start that never reached its first checkpoint left nothing to resume and is redone.
    ``started()`` is told once the folder has been checked, before the first episode.
    """
    run = RunFolder(out_dir)
    with run.lock():
        state = run.state
        if resume and state in ("new", "created"):
            raise RunFolderError(f"--resume: nothing to resume in {run.root}: no checkpoint was written (the run "
                                 "stopped before its first); start it again without --resume")
        if not resume:
            if state in ("checkpointed", "finished") and not overwrite:
                raise RunFolderError(f"{run.root} already holds a {state} run: pass --resume to continue it, "
                                     "--overwrite to start it again, or choose another --out")
            run.clear()
        if started is not None:
            started()
        try:
            return _train_locked(run, agent_config, env_config, resume, progress)
        except WriteError as err:  # a full disk: every file written so far is whole (files.py)
            raise RunFolderError(f"{err}; {run.root} keeps its last checkpoint: free some space, then continue "
                                 "with --resume") from None


@dataclass
class TrainingProgress:
    """Where a run stands: what a checkpoint saves besides the agent, and what resume restores."""

    episodes: int = 0
    frames: int = 0
    updates: int = 0
    wall_before_s: float = 0.0  # training time of the earlier sessions of this run (resumed runs)
    # Per worker, the seed-stream index after its last *recorded* episode: a resume starts there, so
    # episodes that finished but were not recorded (past the target, or after a kill) are replayed.
    next_seed_index: list[int] = field(default_factory=list)

    @classmethod
    def start(cls, workers: int) -> "TrainingProgress":
        return cls(next_seed_index=[0] * workers)

    @classmethod
    def from_checkpoint(cls, state: dict) -> "TrainingProgress":
        return cls(state["episodes"], state["frames"], state["updates"], state["wall_time_s"],
                   list(state["next_seed_index"]))

    def checkpoint_entries(self, wall_s: float) -> dict:
        return {"episodes": self.episodes, "frames": self.frames, "updates": self.updates, "wall_time_s": wall_s,
                "next_seed_index": self.next_seed_index}


class Trainer:
    """One run's training state in one object: the agent, its progress and its files.

    ``step(batch)`` is the whole loop body: store the frames, take the gradient steps they pay
    for, then record every episode that ended (a row of ``metrics.csv``, the loggers, the
    progress bar, a checkpoint when due). With ``training.controlled_vehicles`` K, the K agents'
    episodes of one simulation episode are recorded together, and candidates and checkpoints are
    taken only between such groups, so that a resume never splits one.
    """

    def __init__(self, run: RunFolder, agent_config: AgentConfig, env_config: EnvConfig, agent: DqnAgent,
                 progress: TrainingProgress, loggers: TrainingLoggers, show_progress: bool):
        self.run, self.agent_config, self.env_config, self.agent = run, agent_config, env_config, agent
        self.training = agent_config.training
        self.progress = progress
        self.loggers = loggers
        self.metrics = MetricsFile(run.metrics, METRIC_COLUMNS)
        if progress.episodes:  # resumed: the rows past the checkpoint are played again
            self.metrics.truncate_after(progress.episodes)
        self.agents = self.training.controlled_vehicles
        self.tracker = EpisodeTracker(self.training.workers * self.agents, by_time=self.agents > 1)
        self.start_index = list(progress.next_seed_index)  # where each worker's seed stream starts now
        self.update_debt = 0.0  # gradient steps owed (updates_per_frame may be fractional)
        self.recent: deque = deque(maxlen=50)
        self.t0 = self.last_checkpoint = time.perf_counter()
        self.checkpointed_episodes = progress.episodes  # what --resume would continue from
        self.show_progress = show_progress
        self.bar = tqdm(total=self.training.episodes, initial=progress.episodes, disable=not show_progress, unit="ep",
                        dynamic_ncols=True, mininterval=2.0, desc=agent_config.name)
        validation = self.training.validation
        self.scoring = ScoringWhileTraining(run.root, validation.episodes, validation.collision_rate_limit,
                                            validation.ensemble, validation.stop_hopeless) \
            if validation.episodes and validation.while_training else None

    @property
    def finished(self) -> bool:
        return self.progress.episodes >= self.training.episodes

    def wall_s(self) -> float:
        return self.progress.wall_before_s + time.perf_counter() - self.t0

    def step(self, batch) -> bool:
        """One collected batch; returns whether the run has all its episodes."""
        batch = batch if batch.ndim == 2 else batch.unsqueeze(0)  # always [workers (or agents), time]
        self.agent.store(batch)
        n = batch.numel()
        self.progress.frames += n
        self.agent.epsilon_greedy.step(n)
        mean_td, mean_loss = self._learn(n)
        rows = self.tracker.consume(batch, mean_td, mean_loss)
        for start in range(0, len(rows), self.agents):
            before = self.progress.episodes
            for row in rows[start:start + self.agents]:
                self._record(row)
            self._after_episodes(before)
            if self.finished:
                break
        return self.finished

    def _learn(self, frames: int) -> tuple[float | None, float | None]:
        """The gradient steps ``frames`` new frames pay for; their mean loss and |TD error|."""
        dqn = self.agent_config.dqn
        td_values, loss_values = [], []
        if self.progress.frames >= dqn.warmup_frames:
            self.update_debt += frames * dqn.updates_per_frame
            while self.update_debt >= 1.0:
                loss_value, td = self.agent.update()
                loss_values.append(loss_value)
                td_values.append(td)
                self.progress.updates += 1
                self.update_debt -= 1.0
        if not td_values:
            return None, None
        return float(np.mean(td_values)), float(np.mean(loss_values))

    def _record(self, row: dict) -> None:
        p, tr = self.progress, self.training
        p.episodes += 1
        wall = self.wall_s()
        row.update(episode=p.episodes, frames=p.frames, epsilon=float(self.agent.epsilon_greedy.eps),
                   wall_time_s=wall)
        self.metrics.append(row)
        self.loggers.log(row, p.episodes)
        worker = row["worker"] // self.agents  # an agent's row: its simulation's seed stream
        p.next_seed_index[worker] = training_episode_index(tr.seed, tr.workers, row["seed"]) + 1
        self.recent.append(row)
        self.bar.update(1)
        self.bar.set_postfix(ret=f"{np.mean([r['return'] for r in self.recent]):.1f}",
                             coll=f"{np.mean([r['collision'] for r in self.recent]):.2f}",
                             eps=f"{row['epsilon']:.2f}", fps=f"{p.frames / max(wall, 1e-9):.0f}", refresh=False)

    def _after_episodes(self, before: int) -> None:
        """A candidate, the scoring worker's news and a checkpoint, where due since episode ``before``."""
        p, tr = self.progress, self.training

        def passed(every: int) -> bool:  # a multiple of ``every`` reached (K agents' rows may step over it)
            return p.episodes // every > before // every

        if tr.validation.episodes and (passed(tr.validation.every_episodes) or self.finished):
            candidate = self.run.candidate(p.episodes)
            save_model(candidate, self.agent, self.env_config, p.episodes)
            if self.scoring is not None:
                self.scoring.add(candidate)
        if self.scoring is not None:
            self.scoring.poll()
        overdue = time.perf_counter() - self.last_checkpoint >= tr.checkpoint_every_s
        if passed(tr.checkpoint_every_episodes) or overdue:
            self.checkpoint()

    def checkpoint(self) -> None:
        self.last_checkpoint = time.perf_counter()
        atomic_torch_save({"agent": self.agent.state_dict(), "torch_rng": torch.get_rng_state(),
                           "numpy_rng": np.random.get_state(),
                           **self.progress.checkpoint_entries(self.wall_s())}, self.run.checkpoint)
        self.checkpointed_episodes = self.progress.episodes
        save_model(self.run.model, self.agent, self.env_config, self.progress.episodes)

    def finish(self) -> None:
        """The last checkpoint, the model selection (training.validation) and ``train_summary.json``
        (written last: a kill before it leaves a run that ``--resume`` finishes)."""
        wall = self.wall_s()
        self.checkpoint()
        selected = {}
        if self.training.validation.episodes:
            t0 = time.perf_counter()
            scored = self.scoring.scores if self.scoring is not None else {}  # closed with the training loop
            selection = select_model(self.run, progress=self.show_progress, scored=scored)
            selected = {"model_episodes": selection.episodes, "model_validation": selection.check,
                        "validation_time_s": time.perf_counter() - t0}
        table = read_metrics(self.run.metrics)
        p = self.progress
        write_json(self.run.summary, {
            "name": self.agent_config.name, "episodes": p.episodes, "frames": p.frames, "updates": p.updates,
            "training_wall_time_s": wall, "frames_per_s": p.frames / wall if wall else None,
            "final_epsilon": float(self.agent.epsilon_greedy.eps), "device": str(self.agent.loss_device),
            "last_100_collision_rate": float(table["collision"].tail(100).mean()),
            "last_100_mean_speed": float(table["mean_speed"].tail(100).mean()),
            **selected, "machine": machine_description(),
        })


def _train_locked(run: RunFolder, agent_config: AgentConfig, env_config: EnvConfig, resume: bool,
                  progress: bool) -> RunFolder:
    tr = agent_config.training
    torch.set_num_threads(tr.torch_threads)
    device = torch_device(tr.device)  # a GPU that is not there: before any file
    observation_shape, action_spec = env_spaces(env_config)
    check_controlled_vehicles(agent_config, env_config)
    refuse_controlled_share(env_config, "train")
    state = _checkpoint_to_resume(run, agent_config, env_config) if resume else None
    if state is not None:
        rows = len(read_metrics(run.metrics)) if run.metrics.exists() else 0
        again = f": episodes {state['episodes'] + 1}-{rows} of metrics.csv are played again" if rows > state["episodes"] else ""
        log.warning("resuming %s from its checkpoint at episode %d%s", run.root, state["episodes"], again)
    loggers = TrainingLoggers(tr.loggers, run.root / "logs", agent_config.name)  # a missing package: before any file
    run.write_config(agent_config, env_config)

    torch.manual_seed(tr.seed)
    np.random.seed(tr.seed)  # torchrl's PrioritizedSampler draws from numpy's global generator
    agent = build_dqn(agent_config, observation_shape, action_spec, device)
    where = TrainingProgress.start(tr.workers)
    if state is not None:
        agent.load_state_dict(state["agent"])
        torch.set_rng_state(state["torch_rng"])
        if "numpy_rng" in state:  # checkpoints before 2026-12-17 lack it
            np.random.set_state(state["numpy_rng"])
        where = TrainingProgress.from_checkpoint(state)
    trainer = Trainer(run, agent_config, env_config, agent, where, loggers, progress)
    collector, env = (None, None)
    try:
        if not trainer.finished:
            collector, env = make_collector(agent, env_config, agent_config, trainer.start_index)
            # Ctrl-C / SIGTERM stop between batches, never inside torchrl. A spawned collector process
            # (a GPU run's) stops at once at a Ctrl-C to the process group: deferred() reports the signal.
            with interrupts.deferred():
                for batch in collector:
                    if trainer.step(batch):
                        break
                    if tr.collection == "async":
                        collector.update_policy_weights_()
                    interrupts.check()
    except (KeyboardInterrupt, interrupts.Terminated) as err:  # what a kill costs: the command line says it
        err.episodes_done, err.last_checkpoint = trainer.progress.episodes, trainer.checkpointed_episodes
        raise
    finally:
        trainer.bar.close()
        if trainer.scoring is not None:
            trainer.scoring.close()  # keeps what it scored; finish() hands that to the selection
        if collector is not None:
            collector.shutdown()
        if env is not None and not env.is_closed:
            env.close()
    trainer.finish()
    return run


def check_controlled_vehicles(agent_config: AgentConfig, env_config: EnvConfig) -> None:
    """``training.controlled_vehicles`` > 1 drives the ring's cars in one process (agents/torchrl_env.py)."""
    tr = agent_config.training
    if tr.controlled_vehicles == 1:
        return
    problems = [text for text, wrong in (
        (f"road.network {env_config.road.network} (the ring's: ring)", env_config.road.network != "ring"),
        (f"training.workers {tr.workers} (1: the agents are the batch)", tr.workers != 1),
        (f"training.scenario_mix.share {tr.scenario_mix.share} (0)", tr.scenario_mix.share > 0)) if wrong]
    if problems:
        raise ConfigError(f"training.controlled_vehicles {tr.controlled_vehicles} learns from that many cars of the "
                          f"ring road in one simulation; this config has {', '.join(problems)}")


def _checkpoint_to_resume(run: RunFolder, agent_config: AgentConfig, env_config: EnvConfig) -> dict:
    """The run's checkpoint, after checking that the configuration given is the run's."""
    tr = agent_config.training
    changed = run.changed_keys(agent_config, env_config)
    if changed:
        shown = ", ".join(changed[:5]) + (f" and {len(changed) - 5} more" if len(changed) > 5 else "")
        raise RunFolderError(f"--resume: {run.config} holds another configuration than the one given: {shown} "
                             "differ (only training.episodes and the checkpoint period may change)")
    state = run.load(run.checkpoint)
    if run.summary.exists() and state["episodes"] >= tr.episodes:
        raise RunFolderError(f"--resume: {run.root} already finished its {state['episodes']} episodes: pass a "
                             "larger --episodes to train it further")
    return state
