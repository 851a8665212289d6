"""Tasks run in spawned worker processes, their results in order (``--workers``).

libsumo runs one simulation a process, so each worker drives its own SUMO. The callers' work (episodes
of seeds, scenario samples, model-selection candidates) is independent item by item, so it is cut into
chunks, the chunks run where a worker is free, and the results are put back in order: the tables are
the same with any number of workers. What a task needs travels as plain arguments (a policy function
does not travel between processes: a task loads its policy itself).

The workers are capped at the cores and the chunks (more processes than cores only compete for them).
In :func:`map_chunked` this process drives too: it takes chunks from the end while its helpers start and
take them from the front, each chunk claimed once. A helper costs seconds to start (a learned policy's
worker imports torch), so on work shorter than that this process has done it all before any helper is
up: ``--workers`` is never much slower than one process. At an error or an interrupt the helpers are
killed at once: none goes on playing episodes and writing files after its parent stopped.

Inside :func:`on_ray` the chunks run as Ray tasks on a cluster instead (``benchmark --ray``), cut for the
cluster's CPUs, none in this process; the results are put back in order alike, so the tables are the same.
"""

from __future__ import annotations

import logging
import multiprocessing
import os
import threading
from contextlib import contextmanager
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, as_completed, wait
from typing import Any, Callable, Iterator, Sequence

from tqdm import tqdm

from highway_sumo import interrupts
from highway_sumo.errors import ArgumentError

CHUNK = 5  # items a chunk at most: small enough for the progress bar and the balance of the workers
log = logging.getLogger(__name__)


def start_worker() -> None:
    """A rollout worker's start: it ends with its parent, and its torch (a learned policy's, imported later)
    computes on one thread: the workers are the parallelism, and a small network's steps gain nothing from
    more threads than cores (two workers of two threads each on two cores ran 1.2x one worker)."""
    interrupts.end_with_parent()
    os.environ["OMP_NUM_THREADS"] = "1"  # read by torch at its import, which comes after this


def check_workers(workers: int) -> int:
    if workers < 1:
        raise ArgumentError("workers", workers, "at least one process drives the episodes")
    return workers


def cores() -> int:
    """The cores this process may run on."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not Linux
        return os.cpu_count() or 1


def capped_workers(workers: int, tasks: int) -> int:
    """``workers`` capped at the cores and at ``tasks``, saying so once where the cores cap it (more processes
    than cores only compete for them, each with its SUMO and its memory)."""
    check_workers(workers)
    if workers > cores() and tasks > cores():
        log.warning("workers %d: this machine has %d cores; %d processes drive the work", workers, cores(), cores())
    return max(1, min(workers, cores(), tasks))


def runs_here(workers: int, tasks: int) -> bool:
    """Whether :func:`in_order` runs ``tasks`` tasks in this process (one worker, or nothing to share)."""
    return workers == 1 or tasks <= 1


def chunked(items: Sequence, workers: int) -> list[list]:
    """``items`` cut in order into chunks of at most CHUNK; few items still give every worker a chunk."""
    size = max(1, min(CHUNK, -(-len(items) // workers)))
    return [list(items[k:k + size]) for k in range(0, len(items), size)]


def kill(pool: ProcessPoolExecutor) -> None:
    """End ``pool``'s workers now, wherever they are (shutdown alone lets a running task finish: an
    interrupted evaluation went on playing for 16-39 s). ``_processes`` is the pool's own table of its
    workers; Python 3.14's ``kill_workers`` does the same."""
    processes = list((getattr(pool, "_processes", None) or {}).values())
    for process in processes:
        if process.is_alive():
            process.kill()
    pool.shutdown(wait=False, cancel_futures=True)
    for process in processes:
        process.join(timeout=5)


# ------------------------------------------------------------------ this process and its helpers share chunks
_claims = None  # a helper's view of the chunks claimed, set by its initializer (multiprocessing.Array)


def _start_helper(claims) -> None:
    global _claims
    start_worker()
    _claims = claims


def _claim(claims, k: int) -> bool:
    """Claim chunk ``k`` for the caller; False where another process has it already."""
    with claims.get_lock():
        if claims[k]:
            return False
        claims[k] = 1
        return True


def _claimed_task(task: Callable, k: int, arguments: tuple):
    """A helper's: ``task(*arguments)`` where it claims chunk ``k`` first, else nothing (the parent runs it)."""
    return (True, task(*arguments)) if _claim(_claims, k) else (False, None)


def map_chunked(task: Callable, items: Sequence, workers: int, bar: tqdm, *fixed) -> list:
    """``task(*fixed, chunk)`` over ``items`` cut into chunks (:func:`chunked`), each returning one result per
    item of its chunk, in this process and up to ``workers - 1`` helper processes: every item's result, in
    order."""
    items = list(items)
    if _ray is not None:
        chunks = chunked(items, _ray_cpus)
        return [result for part in _on_cluster(task, [(*fixed, c) for c in chunks], bar, [len(c) for c in chunks])
                for result in part]
    workers = capped_workers(workers, len(chunked(items, check_workers(workers))))
    chunks = chunked(items, workers)
    arguments = [(*fixed, chunk) for chunk in chunks]
    if runs_here(workers, len(chunks)):
        parts = in_order(task, arguments, 1, bar, [len(c) for c in chunks])
    else:
        parts = _shared(task, arguments, workers - 1, bar, [len(c) for c in chunks])
    return [result for part in parts for result in part]


def _shared(task: Callable, arguments: list[tuple], helpers: int, bar: tqdm, sizes: Sequence[int]) -> list:
    context = multiprocessing.get_context("spawn")
    claims = context.Array("b", len(arguments))
    results: list = [None] * len(arguments)
    pool = ProcessPoolExecutor(helpers, mp_context=context, initializer=_start_helper, initargs=(claims,))
    try:
        with interrupts.children_ignore_ctrl_c():  # a Ctrl-C to the process group is this process's alone
            futures = {k: pool.submit(_claimed_task, task, k, a) for k, a in enumerate(arguments)}
        mine = set()
        for k in reversed(range(len(arguments))):  # from the end, while the helpers take from the front
            if _claim(claims, k):
                results[k] = task(*arguments[k])
                mine.add(k)
                bar.update(sizes[k])
        theirs = {futures[k]: k for k in range(len(arguments)) if k not in mine}
        if not theirs:
            log.warning("workers %d: this process drove all the work before a helper process had started (each "
                        "starts its own SUMO, and torch for a network): on work this short one process is as fast",
                        helpers + 1)
        pending: set[Future] = set(theirs)
        while pending:
            done, pending = wait(pending, return_when=FIRST_COMPLETED)
            for future in done:
                ran, result = future.result()
                if not ran:  # cannot be: this process claimed every chunk it did not run
                    raise RuntimeError(f"chunk {theirs[future]} was run by no process")
                results[theirs[future]] = result
                bar.update(sizes[theirs[future]])
    finally:
        kill(pool)  # the work is done, or an error or an interrupt came: no helper goes on
    return results


def in_order(task: Callable, arguments: list[tuple], workers: int, bar: tqdm, sizes: Sequence[int],
             finished: Callable | None = None, initializer: Callable = start_worker,
             initargs: tuple = ()) -> list:
    """``task(*a)`` for each tuple of ``arguments``, the results in their order: here (:func:`runs_here`),
    else in ``workers`` spawned processes (capped: :func:`capped_workers`) started by
    ``initializer(*initargs)``, which must call ``interrupts.end_with_parent`` (the default does: the call at
    the package's import comes before multiprocessing knows its parent, so a worker makes it again). ``bar``
    advances by each task's size and ``finished(result)`` is told each result as it completes."""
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
    pool = ProcessPoolExecutor(capped_workers(workers, len(arguments)), mp_context=context, initializer=initializer,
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
        kill(pool)  # a worker's error or a Ctrl-C: no waiting for the tasks still running
        raise
    pool.shutdown()
    return results


# ------------------------------------------------------------------ chunks as Ray tasks
_ray: Any = None  # the ray module while the chunks run on a cluster (inside on_ray); None: here
_ray_cpus = 1
_ray_remotes: dict[Callable, Any] = {}
_ray_stop = threading.Event()  # set by cancel_ray_chunks: every thread waiting on chunks cancels them and stops


def connect_ray(address: str, cpus: int):
    """The ray module, connected to the cluster at ``address`` (``auto``, an address, or ``local`` to start one
    of ``cpus`` CPUs in this machine, which ends with this process)."""
    try:
        import ray
    except ImportError:
        raise ArgumentError("ray", address, "Ray is not installed: pip install 'highway-sumo[ray]'") from None
    if not ray.is_initialized():
        if address == "local":
            ray.init(num_cpus=cpus, include_dashboard=False, log_to_driver=False)
        else:
            ray.init(address=address, log_to_driver=False)
    return ray


@contextmanager
def on_ray(address: str, cpus: int) -> Iterator[None]:
    """Inside: every chunk of :func:`map_chunked` (episodes, samples, baselines) is a Ray task on the cluster at
    ``address`` (:func:`connect_ray`), from any thread of this process."""
    global _ray, _ray_cpus
    ray = connect_ray(address, cpus)
    _ray, _ray_cpus = ray, max(1, int(ray.cluster_resources().get("CPU", 1)))
    _ray_stop.clear()
    _ray_remotes.clear()  # a remote function belongs to its session
    try:
        yield
    finally:
        _ray_stop.set()
        _ray = None


def cancel_ray_chunks() -> None:
    """Inside :func:`on_ray`: every thread's chunks are cancelled on the cluster, and a thread that asks for more
    gets an error (its caller stopped)."""
    _ray_stop.set()


def on_cluster() -> bool:
    """Whether the chunks run on a Ray cluster now (none may run in this process then)."""
    return _ray is not None


def _on_cluster(task: Callable, arguments: list[tuple], bar: tqdm, sizes: Sequence[int]) -> list:
    ray = _ray
    if _ray_stop.is_set():
        raise RuntimeError("the Ray chunks were cancelled: the benchmark stopped")
    if task not in _ray_remotes:
        _ray_remotes[task] = ray.remote(num_cpus=1)(task)
    remote = _ray_remotes[task]
    pending = {remote.remote(*a): k for k, a in enumerate(arguments)}
    results: list = [None] * len(arguments)
    try:
        while pending:
            if _ray_stop.is_set():
                raise RuntimeError("the Ray chunks were cancelled: the benchmark stopped")
            done, _ = ray.wait(list(pending), num_returns=1, timeout=1.0)
            for ref in done:
                k = pending.pop(ref)
                results[k] = ray.get(ref)
                bar.update(sizes[k])
    finally:
        for ref in pending:  # an error or an interrupt: the cluster plays none of the rest
            ray.cancel(ref, force=True)
    return results
