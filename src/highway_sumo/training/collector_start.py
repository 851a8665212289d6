"""How the async collector's process starts: forked where it can be, and within a deadline.

Forked (:func:`forked`), the process starts with this one's modules instead of importing them again,
and leaves signals sent to the whole process group to the training process. The deadline
(:func:`start_within`): torchrl 0.14.1's collector process can, rarely, hang before it reports
ready (a garbage collection inside a thread start runs a weight-sync scheme's ``__del__``:
docs/training.md), and torchrl waits for it on a pipe without a timeout: the run would sit there
forever, printing nothing. Past ``training.collector_start_timeout_s`` the processes started under
the watch are killed, which turns torchrl's wait into an error; the collector is then built once
more, and a second miss is one clear error.
"""

from __future__ import annotations

import contextlib
import multiprocessing
import os
import signal
import threading
from typing import Callable, Iterator, TypeVar

from highway_sumo.errors import HighwaySumoError

T = TypeVar("T")
START_ATTEMPTS = 2


class CollectorStartError(HighwaySumoError, RuntimeError):
    """The async collector's process did not report ready in time, twice."""


@contextlib.contextmanager
def kill_new_processes_after(seconds: float) -> Iterator[threading.Event]:
    """Within the block: after ``seconds``, kill every process started since it began (set the event
    yielded). Leaving the block disarms it."""
    before = set(multiprocessing.active_children())
    expired = threading.Event()

    def expire() -> None:
        expired.set()
        for process in multiprocessing.active_children():
            if process not in before:
                process.kill()

    timer = threading.Timer(seconds, expire)
    timer.daemon = True
    timer.start()
    try:
        yield expired
    finally:
        timer.cancel()


_forking = False  # True while forked() is open: see _leave_signals_to_the_trainer


def _leave_signals_to_the_trainer() -> None:
    """In a process forked for the collector: a Ctrl-C (or SIGTERM) sent to the whole process group is
    the training process's to handle (it stops between batches and shuts the collector down). Were the
    collector's process to stop at once, the trainer could wait forever for its weights' acknowledgement."""
    if _forking:
        signal.signal(signal.SIGINT, signal.SIG_IGN)
        signal.signal(signal.SIGTERM, signal.SIG_IGN)


os.register_at_fork(after_in_child=_leave_signals_to_the_trainer)


@contextlib.contextmanager
def forked() -> Iterator[None]:
    """Within the block, processes that torchrl starts are forked from this one (torchrl uses
    multiprocessing's default start method) and leave signals to it; the start method before after."""
    global _forking
    previous = multiprocessing.get_start_method(allow_none=True)
    multiprocessing.set_start_method("fork", force=True)
    _forking = True
    try:
        yield
    finally:
        _forking = False
        multiprocessing.set_start_method(previous, force=True)


def start_within(build: Callable[[], T], seconds: float, shutdown: Callable[[T], None]) -> T:
    """``build()`` (which starts processes), killed and tried again where it has not returned within
    ``seconds``; ``shutdown`` closes a result that came back only after the deadline had fired."""
    for _ in range(START_ATTEMPTS):
        with kill_new_processes_after(seconds) as expired:
            try:
                built = build()
            except Exception:
                if not expired.is_set():
                    raise
                continue  # torchrl's error about the process we killed
        if not expired.is_set():
            return built
        shutdown(built)  # ready just as the deadline fired: its process was killed all the same
    raise CollectorStartError(
        f"training.collection async: the collector process did not report ready within {seconds:g} s, "
        f"{START_ATTEMPTS} times (training.collector_start_timeout_s); on a busy machine raise it, else run "
        "again (with --resume where a checkpoint was written) or use training.collection: sync")
