"""Writing files so that a kill at any moment leaves either the old file or the new one, whole.

The text goes to a temporary file beside the target, is flushed to disk, then renamed over it.
Below every layer: the SUMO network files and the run folders both write this way.
"""

from __future__ import annotations

import contextlib
import fcntl
import io
import json
import os
import tempfile
import time
from pathlib import Path
from typing import BinaryIO, Callable, Iterator

from highway_sumo.errors import HighwaySumoError

FILE_MODE = 0o644  # mkstemp makes 0600 files; results are meant to be read by others too


class WriteError(HighwaySumoError, OSError):
    """A file could not be written (a full disk, a folder where a file goes...); nothing half-written is left."""


def _write_temp(path: Path, data: bytes) -> str:
    """``data`` in a temporary file beside ``path``, flushed to disk; its name. A failure leaves no file."""
    tmp = None
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
        with os.fdopen(fd, "wb") as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())
        os.chmod(tmp, FILE_MODE)
        return tmp
    except BaseException as err:
        if tmp is not None and os.path.exists(tmp):
            os.unlink(tmp)
        if isinstance(err, OSError):
            raise WriteError(f"cannot write {path}: {err.strerror or err}") from None
        raise


def atomic_write_many(files: dict[Path, bytes]) -> None:
    """Write several files all or none: every one goes to a temporary file first, and only when all are
    on disk are they renamed into place (a full disk after the first of four tables leaves none)."""
    written: dict[Path, str] = {}
    try:
        for path, data in files.items():
            written[Path(path)] = _write_temp(Path(path), data)
    except BaseException:
        for tmp in written.values():
            os.unlink(tmp)
        raise
    for path, tmp in written.items():
        os.replace(tmp, path)


def atomic_write_bytes(path: Path, data: bytes) -> None:
    atomic_write_many({Path(path): data})


def atomic_write_text(path: Path, text: str) -> None:
    atomic_write_bytes(path, text.encode())


def write_json(path: Path, data) -> None:
    """``data`` as indented JSON, written atomically."""
    atomic_write_text(path, json.dumps(data, indent=2, default=str) + "\n")


def atomic_write_with(path: Path, write: Callable[[BinaryIO], None]) -> Path:
    """What ``write`` writes to a file object (a figure's savefig, an image's save) into ``path``, whole."""
    buffer = io.BytesIO()
    write(buffer)
    atomic_write_bytes(path, buffer.getvalue())
    return Path(path)


def ensure_writable(folder: Path) -> Path:
    """Create ``folder`` and prove a file can be written there, before any work is spent: a
    read-only or missing-permission output then fails at once with one line naming it."""
    folder = Path(folder)
    if folder.exists() and not folder.is_dir():
        raise HighwaySumoError(f"{folder} is a file, not a folder: name a folder for the output")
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
        since = time.strftime("%Y-%m-%d %H:%M:%S UTC", time.gmtime())
        # A kill skips the `finally` below, so the text may outlive the lock (flock dies with its process).
        try:
            handle.write(f"process {os.getpid()} has been {activity} into it since {since} (if that process has "
                         "ended, this line is stale and the folder is free)")
            handle.flush()
        except OSError as err:  # a full disk: the lock holds without its text
            handle.truncate(0)
            raise WriteError(f"cannot write to {folder}: {err.strerror or err}") from None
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
