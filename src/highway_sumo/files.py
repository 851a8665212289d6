"""Writing files so that a kill at any moment leaves either the old file or the new one, whole.

The text goes to a temporary file beside the target, is flushed to disk, then renamed over it.
Below every layer: the SUMO network files and the run folders both write this way.
"""

from __future__ import annotations

import contextlib
import fcntl
import os
import tempfile
from pathlib import Path
from typing import Iterator

from highway_sumo.errors import HighwaySumoError

FILE_MODE = 0o644  # mkstemp makes 0600 files; results are meant to be read by others too


def atomic_write_bytes(path: Path, data: bytes) -> None:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())
        os.chmod(tmp, FILE_MODE)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def atomic_write_text(path: Path, text: str) -> None:
    atomic_write_bytes(path, text.encode())


def ensure_writable(folder: Path) -> Path:
    """Create ``folder`` and prove a file can be written there, before any work is spent: a
    read-only or missing-permission output then fails at once with one line naming it."""
    folder = Path(folder)
    try:
        folder.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryFile(dir=folder):
            pass
    except OSError as err:
        raise HighwaySumoError(f"cannot write to {folder}: {err.strerror or err}") from None
    return folder


class FolderInUseError(HighwaySumoError):
    pass


@contextlib.contextmanager
def exclusive_folder(folder: Path, activity: str) -> Iterator[Path]:
    """Held while one process writes ``folder`` (``activity``: "training", "evaluating"): a second
    process fails at once, naming the first. The lock (flock on ``.lock``) dies with its process."""
    folder = ensure_writable(folder)
    with open(folder / ".lock", "a+") as handle:
        try:
            fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            handle.seek(0)
            holder = handle.read().strip() or "another process"
            raise FolderInUseError(f"{folder} is in use: {holder}") from None
        handle.seek(0)
        handle.truncate()
        handle.write(f"process {os.getpid()} is {activity} into it")
        handle.flush()
        try:
            remove_stale_temp_files(folder)
            yield folder
        finally:
            handle.seek(0)
            handle.truncate()


def remove_stale_temp_files(folder: Path) -> list[Path]:
    """The temporary files an interrupted atomic write left (a kill between write and rename)."""
    stale = sorted(Path(folder).glob(".*.tmp"))
    for path in stale:
        path.unlink(missing_ok=True)
    return stale
