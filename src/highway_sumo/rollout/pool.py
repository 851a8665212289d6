"""Tasks run in spawned worker processes, their results in order (``--workers``).

libsumo runs one simulation a process, so each worker drives its own SUMO. The callers' work (episodes
of seeds, scenario samples, model-selection candidates) is independent item by item, so it is cut into
chunks, the chunks run where a worker is free, and the results are put back in order: the tables are
the same with any number of workers. What a task needs travels as plain arguments (a policy function
does not travel between processes: a task loads its policy itself).
"""

from __future__ import annotations

import multiprocessing
from concurrent.futures import ProcessPoolExecutor, as_completed
from typing import Callable, Sequence

from tqdm import tqdm

from highway_sumo import interrupts
from highway_sumo.errors import ArgumentError

CHUNK = 5  # items a chunk at most: small enough for the progress bar and the balance of the workers


def check_workers(workers: int) -> int:
    if workers < 1:
        raise ArgumentError("workers", workers, "at least one process drives the episodes")
    return workers


def runs_here(workers: int, tasks: int) -> bool:
    """Whether :func:`in_order` runs ``tasks`` tasks in this process (one worker, or nothing to share)."""
    return workers == 1 or tasks <= 1


def chunked(items: Sequence, workers: int) -> list[list]:
    """``items`` cut in order into chunks of at most CHUNK; few items still give every worker a chunk."""
    size = max(1, min(CHUNK, -(-len(items) // workers)))
    return [list(items[k:k + size]) for k in range(0, len(items), size)]


def map_chunked(task: Callable, items: Sequence, workers: int, bar: tqdm, *fixed) -> list:
    """``task(*fixed, chunk)`` over ``items`` cut into chunks (:func:`chunked`), each returning one result per
    item of its chunk, in ``workers`` processes (:func:`in_order`): every item's result, in order."""
    chunks = chunked(list(items), check_workers(workers))
    parts = in_order(task, [(*fixed, chunk) for chunk in chunks], workers, bar, [len(c) for c in chunks])
    return [result for part in parts for result in part]


def in_order(task: Callable, arguments: list[tuple], workers: int, bar: tqdm, sizes: Sequence[int],
             finished: Callable | None = None, initializer: Callable = interrupts.end_with_parent,
             initargs: tuple = ()) -> list:
    """``task(*a)`` for each tuple of ``arguments``, the results in their order: here (:func:`runs_here`),
    else in ``workers`` spawned processes started by ``initializer(*initargs)``, which must call
    ``interrupts.end_with_parent`` (the default does: the call at the package's import comes before
    multiprocessing knows its parent, so a worker makes it again). ``bar`` advances by each task's size
    and ``finished(result)`` is told each result as it completes."""
    if runs_here(workers, len(arguments)):
        results = []
        for a, size in zip(arguments, sizes):
            results.append(task(*a))
            bar.update(size)
            if finished:
                finished(results[-1])
        return results
    context = multiprocessing.get_context("spawn")
    results: list = [None] * len(arguments)
    pool = ProcessPoolExecutor(min(workers, len(arguments)), mp_context=context, initializer=initializer,
                               initargs=initargs)
    try:
        with interrupts.children_ignore_ctrl_c():  # a Ctrl-C to the process group is this process's alone
            futures = {pool.submit(task, *a): k for k, a in enumerate(arguments)}
        for future in as_completed(futures):
            k = futures[future]
            results[k] = future.result()
            bar.update(sizes[k])
            if finished:
                finished(results[k])
    except BaseException:
        # a worker's error or a Ctrl-C: no waiting for the tasks still running; the workers end with
        # this process (interrupts.end_with_parent)
        pool.shutdown(wait=False, cancel_futures=True)
        raise
    pool.shutdown()
    return results
