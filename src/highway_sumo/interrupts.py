"""Ctrl-C and SIGTERM that stop a command cleanly.

An exception raised at an arbitrary point inside torch or torchrl can break their own cleanup (a
context manager half-entered), and a process killed by SIGTERM's default action skips every
``finally``: collectors stay up and the resource tracker reports leaked semaphores. So the command
line runs inside :func:`handled_signals`; code with a loop that may stop between iterations (training)
runs it inside :func:`deferred` and calls :func:`check` at its safe points. Elsewhere the signal
raises at once, as Python's own Ctrl-C does. A second signal while one is deferred raises at once.
"""

from __future__ import annotations

import contextlib
import ctypes
import ctypes.util
import os
import signal
import threading
import time
from typing import Iterator

PR_SET_PDEATHSIG = 1  # linux/prctl.h


class Terminated(BaseException):
    """SIGTERM, raised like KeyboardInterrupt so that cleanup runs."""


_depth = 0  # how many deferred() blocks are open
_pending: BaseException | None = None


def _exception(signum: int) -> BaseException:
    return KeyboardInterrupt() if signum == signal.SIGINT else Terminated()


def _handler(signum, frame) -> None:
    global _pending
    if _depth and _pending is None:
        _pending = _exception(signum)  # raised at the next check()
        return
    raise _exception(signum)


@contextlib.contextmanager
def handled_signals() -> Iterator[None]:
    """SIGINT and SIGTERM handled as above while inside (the main thread only, as Python requires)."""
    previous = {sig: signal.signal(sig, _handler) for sig in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)


@contextlib.contextmanager
def deferred() -> Iterator[None]:
    """Inside: a signal waits for the next :func:`check` instead of raising wherever the code is."""
    global _depth
    _depth += 1
    try:
        yield
    except Exception:
        # The block failed while a signal waited (e.g. a worker process that the same Ctrl-C to the
        # process group stopped at once): the signal is what to report, not the failure it caused.
        check()
        raise
    finally:
        _depth -= 1


def check() -> None:
    """Raise the signal that arrived since the last check, if any."""
    global _pending
    if _pending is not None:
        pending, _pending = _pending, None
        raise pending


@contextlib.contextmanager
def children_ignore_ctrl_c() -> Iterator[None]:
    """Processes started inside ignore SIGINT from their first instruction (a spawned interpreter keeps
    an inherited SIG_IGN), so that a terminal's Ctrl-C to the process group is this process's alone and
    no child prints a traceback of its own. A SIGINT meanwhile waits, blocked, for this process's handler."""
    if threading.current_thread() is not threading.main_thread():  # signal.signal works in the main thread only
        yield
        return
    signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)
        signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT})


def end_with_parent() -> None:
    """In a worker process that multiprocessing started: end when the process that started it dies, even by
    SIGKILL (the OOM killer's), which no ``daemon`` flag or ``finally`` survives. Linux: the kernel sends it
    SIGKILL (``prctl(PR_SET_PDEATHSIG)``); elsewhere a thread polls the parent's pid once a second. Outside
    such a worker it does nothing. A worker of ours calls it first thing in its target or its pool's
    initializer: the call at ``highway_sumo``'s import only counts where the package is first imported
    once the worker runs (multiprocessing sets the parent after a spawned worker has unpickled its start,
    which imports the package)."""
    import multiprocessing

    parent_process = multiprocessing.parent_process()
    if parent_process is None or parent_process.pid is None:
        return
    if not _alive(parent_process.pid):  # it died before the signal could be asked for
        os._exit(1)
    parent = os.getppid()  # the process that forked this one: the starter, or a forkserver that ends with it
    try:
        libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6", use_errno=True)
        if libc.prctl(PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0) != 0:
            raise OSError(ctypes.get_errno(), "prctl")
    except (OSError, AttributeError):
        def watch() -> None:
            while os.getppid() == parent:
                time.sleep(1.0)
            os._exit(1)

        threading.Thread(target=watch, name="parent watch", daemon=True).start()
    if os.getppid() != parent:  # it died while the signal was asked for
        os._exit(1)


def end_with_forking_parent(parent: int) -> None:
    """In a child made by ``os.fork`` of process ``parent``: end when it dies (the death signal a process asked
    for is not inherited by its forks: a planner's rollouts outlived their killed parent by 5 s). Linux only;
    elsewhere the fork is short-lived and ends on its own."""
    try:
        libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6", use_errno=True)
        libc.prctl(PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)
    except (OSError, AttributeError):
        return
    if os.getppid() != parent:  # it died before the signal was asked for
        os._exit(1)


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True
