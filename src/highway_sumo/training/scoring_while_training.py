"""Candidates scored while training goes on (``training.validation.while_training``).

Training in the deterministic sync mode runs in one process on one core; on a 2-core machine the
other core idles until model selection starts. Here one spawned process scores each candidate on
the validation seeds as soon as training saves it, so that at the end of training only the last
few are left for :func:`~highway_sumo.training.selection.select_model`. When a backlog forms, the
newest candidate goes first: the later networks are mostly the better ones, and the sooner the
best are scored in full, the sooner the hopeless ones stop (``stop_hopeless``). A candidate scores
the same here as after training (SUMO is deterministic, the file never changes), and a stopped one
can never be among ``model.pt``'s networks, whatever the order: ``model.pt`` is the same.

What is still being scored when training ends is dropped and scored again by the selection, as is
everything after a failure of the process: nothing here can change or lose a result.
"""

from __future__ import annotations

import multiprocessing
import queue
from pathlib import Path

from highway_sumo import interrupts
from highway_sumo.training import selection


def _score_candidates(root: Path, tasks, results, episodes: int, hopeless_above: float, ensemble: int) -> None:
    """The worker process: score each candidate path that ``tasks`` sends, until the trainer ends it (or dies)."""
    interrupts.end_with_parent()
    import torch
    torch.set_num_threads(1)
    in_full: list[int] = []  # collisions of the candidates scored in full, as selection's bound reads them
    bound = selection.HopelessBound()
    while True:
        path = tasks.get()
        bound.update(in_full, ensemble)
        score = selection.random_traffic_score(root, path, episodes, hopeless_above, bound)
        if not score["stopped"]:
            in_full.append(score["collisions"])
        results.put((path, score))


class ScoringWhileTraining:
    """Hands each new candidate to a worker process (started with the first one) and keeps its scores
    (``scores``: candidate file name -> the scores selection's ``random_traffic_score`` gives)."""

    def __init__(self, root: Path, episodes: int, collision_rate_limit: float, ensemble: int, stop_hopeless: bool):
        self.root, self.episodes, self.ensemble = root, episodes, ensemble
        self.hopeless_above = selection.hopeless_collisions(collision_rate_limit, episodes, stop_hopeless)
        self.scores: dict[str, dict] = {}
        self._waiting: list[Path] = []  # saved, not yet sent; the newest is sent first
        self._busy = False  # the worker holds a candidate
        self._process = None
        self._closed = False

    def add(self, candidate: Path) -> None:
        """A candidate just saved (whole: atomic_torch_save renamed it into place)."""
        if self._closed:
            return
        if self._process is None:
            self._start()
        self._waiting.append(candidate)
        self.poll()

    def poll(self) -> None:
        """Take the scores that came in and send the worker the next candidate; never waits."""
        if self._process is None or self._closed:
            return
        try:
            while True:
                path, score = self._results.get_nowait()
                self.scores[path.name] = score
                self._busy = False
        except queue.Empty:
            pass
        if not self._busy and self._waiting and self._process.is_alive():
            self._tasks.put(self._waiting.pop())
            self._busy = True

    def close(self) -> None:
        """Keep the scores that came in, and end the worker at once (what it holds is scored again)."""
        if self._process is None or self._closed:
            self._closed = True
            return
        self.poll()
        self._closed = True
        self._process.terminate()
        self._process.join()
        for q in (self._tasks, self._results):
            q.cancel_join_thread()  # the queues' feeder threads must not wait for a reader that is gone
            q.close()

    def _start(self) -> None:
        context = multiprocessing.get_context("spawn")  # a fresh interpreter: libsumo allows one simulation a process
        self._tasks, self._results = context.Queue(), context.Queue()
        self._process = context.Process(
            target=_score_candidates, name="highway-sumo candidate scoring", daemon=True,
            args=(self.root, self._tasks, self._results, self.episodes, self.hopeless_above, self.ensemble))
        with interrupts.children_ignore_ctrl_c():  # a Ctrl-C to the process group is the trainer's to handle
            self._process.start()
