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
import signal
import threading
from typing import Iterator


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
