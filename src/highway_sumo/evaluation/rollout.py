"""A policy driven over many seeds or scenario samples, here or in worker processes (``--workers``).

libsumo runs one simulation a process, so each worker drives its own SUMO. Episodes and samples are
independent (an episode is a function of its seed, a sample of its index), so the work is cut into
chunks in order, the chunks run where a worker is free, and the results are put back in order: the
tables are the same with any number of workers. A worker loads the policy from its spec itself (a
policy function does not travel between processes).
"""

from __future__ import annotations

import multiprocessing
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path
from typing import Callable, Sequence

from tqdm import tqdm

from highway_sumo import interrupts
from highway_sumo.config import EnvConfig, make_config
from highway_sumo.env.episode import run_episode
from highway_sumo.env.highway_env import HighwaySumoEnv
from highway_sumo.errors import ConfigError
from highway_sumo.evaluation.policy import PolicySpec, load_policy

CHUNK = 5  # seeds a task at most: small enough for the progress bar and the balance of the workers


def check_workers(workers: int) -> int:
    if workers < 1:
        raise ConfigError(f"--workers {workers}: at least one process drives the episodes")
    return workers


def in_order(task: Callable, chunks: list[tuple], workers: int, bar: tqdm, sizes: list[int]) -> list:
    """``task(*chunk)`` for each chunk, the results in the chunks' order: here with one worker, else in
    ``workers`` spawned processes; ``bar`` advances by each chunk's size as it completes."""
    if workers == 1 or len(chunks) <= 1:
        results = []
        for chunk, size in zip(chunks, sizes):
            results.append(task(*chunk))
            bar.update(size)
        return results
    context = multiprocessing.get_context("spawn")
    results: list = [None] * len(chunks)
    # end_with_parent as the initializer: the call at the package's import comes before multiprocessing knows
    # its parent (a spawned worker imports the package while it unpickles its start), so it does nothing here
    pool = ProcessPoolExecutor(min(workers, len(chunks)), mp_context=context, initializer=interrupts.end_with_parent)
    try:
        with interrupts.children_ignore_ctrl_c():  # a Ctrl-C to the process group is this process's alone
            futures = {pool.submit(task, *chunk): k for k, chunk in enumerate(chunks)}
        for future in as_completed(futures):
            k = futures[future]
            results[k] = future.result()
            bar.update(sizes[k])
    except BaseException:
        # a worker's error or a Ctrl-C: no waiting for the chunks still running; the workers end with
        # this process (interrupts.end_with_parent)
        pool.shutdown(wait=False, cancel_futures=True)
        raise
    pool.shutdown()
    return results


def episode_chunk(spec: PolicySpec, config_json: dict, overrides: dict, seeds: list[int],
                  fcd: str | None) -> list[tuple[dict, list[dict]]]:
    """The episodes of ``seeds`` in one simulation: each one's summary and the infos of its steps."""
    policy = load_policy(spec)
    env = HighwaySumoEnv(make_config(config_json, source="the evaluation's scenario"), fcd_output=fcd, **overrides)
    try:
        return [run_episode(env, policy.act, seed) for seed in seeds]
    finally:
        env.close()


def episodes(spec: PolicySpec, env_config: EnvConfig, overrides: dict, seeds: Sequence[int], fcd: Path | None,
             workers: int, bar: tqdm, act: Callable | None = None) -> list[tuple[dict, list[dict]]]:
    """Every episode of ``seeds``, in order; ``act`` (the loaded policy's) drives here with one worker."""
    seeds = list(seeds)
    if check_workers(workers) == 1 and act is not None:
        env = HighwaySumoEnv(env_config, fcd_output=fcd, **overrides)
        try:
            out = []
            for seed in seeds:
                out.append(run_episode(env, act, seed))
                bar.set_postfix(collisions=sum(summary["collision"] for summary, _ in out), refresh=False)
                bar.update()
            return out
        finally:
            env.close()
    size = max(1, min(CHUNK, -(-len(seeds) // workers)))  # few episodes: still one chunk for every worker
    chunks = [seeds[k:k + size] for k in range(0, len(seeds), size)]
    config_json = env_config.model_dump(mode="json")
    parts = in_order(episode_chunk, [(spec, config_json, overrides, c, None if fcd is None else str(fcd))
                                     for c in chunks], workers, bar, [len(c) for c in chunks])
    return [episode for part in parts for episode in part]
