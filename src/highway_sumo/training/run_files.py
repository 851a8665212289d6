"""The files of a run folder, written so that a kill at any moment leaves them readable.

- ``config.yaml``: the resolved agent and env configuration, under a digest of itself (a file cut short is
  refused, not read with defaults in the keys it lost);
- ``metrics.csv``: one row per episode, each appended by a single ``write`` of a whole line;
- ``checkpoint.pt`` and ``model.pt``: written to a temporary file, then renamed over the old one;
- ``train_summary.json``, ``evaluation/...``: likewise written whole, then renamed.
"""

from __future__ import annotations

import contextlib
import csv
import hashlib
import io
import logging
import os
import shutil
from pathlib import Path
from typing import Any, Iterable

import pandas as pd
import yaml
from pydantic import ValidationError

from highway_sumo.config import AgentConfig, EnvConfig
from highway_sumo.errors import HighwaySumoError
from highway_sumo.files import FolderInUseError, atomic_write_bytes, atomic_write_text, exclusive_folder

log = logging.getLogger(__name__)

CONFIG_DIGEST_PREFIX = "# sha256 of the lines below: "
# what a resume may change (docs/training.md): how long the run trains, how often it checkpoints, how
# long its collector may take to start, and what it logs; every other key makes another run
RESUMABLE_TRAINING_KEYS = ("episodes", "checkpoint_every_episodes", "checkpoint_every_s",
                           "collector_start_timeout_s", "loggers")


def _differences(saved: Any, given: Any, prefix: str) -> list[str]:
    """The dotted keys whose values differ between two dumped configs."""
    if isinstance(saved, dict) and isinstance(given, dict):
        return [key for name in sorted(set(saved) | set(given))
                for key in _differences(saved.get(name), given.get(name), f"{prefix}{name}.")]
    return [] if saved == given else [prefix.rstrip(".")]


def _digest(text: str) -> str:
    return hashlib.sha256(text.encode()).hexdigest()


class RunFolderError(HighwaySumoError):
    pass


def atomic_torch_save(obj: Any, path: Path) -> None:
    import torch  # here, not at the top: evaluating a fixed policy needs no torch (~3 s of import)

    buffer = io.BytesIO()
    torch.save(obj, buffer)
    atomic_write_bytes(path, buffer.getvalue())


class MetricsFile:
    """An append-only CSV: the header once, then whole rows, each in one ``os.write``."""

    def __init__(self, path: Path, columns: list[str]):
        self.path, self.columns = path, columns
        if not path.exists() or path.stat().st_size == 0:
            atomic_write_text(path, self._line(columns))
            return
        with path.open(newline="") as f:
            header = next(csv.reader(f), [])
        if header != columns:  # a run begun by another version, resumed: its rows keep the file's columns
            log.warning("%s has the columns of another version (%s); a resume writes those", path,
                        ", ".join(sorted(set(header) ^ set(columns))) or "in another order")
            self.columns = header

    def _line(self, values: Iterable[Any]) -> str:
        out = io.StringIO()
        csv.writer(out, lineterminator="\n").writerow(values)
        return out.getvalue()

    def append(self, row: dict[str, Any]) -> None:
        """One whole row or none: a short write (a full disk) is cut back to the last whole row."""
        line = self._line(row.get(c, "") for c in self.columns).encode()
        fd = os.open(self.path, os.O_WRONLY | os.O_APPEND)
        try:
            size = os.fstat(fd).st_size
            try:
                written, reason = os.write(fd, line), "short write"
            except OSError as err:
                written, reason = -1, err.strerror
            if written != len(line):
                os.ftruncate(fd, size)
                raise RunFolderError(f"cannot append to {self.path} ({reason}); it keeps its last whole row")
        finally:
            os.close(fd)

    def truncate_after(self, episodes: int) -> None:
        """Keep the rows of episodes 1..episodes (a resume replays the rest)."""
        table = read_metrics(self.path)
        atomic_write_text(self.path, table[table["episode"] <= episodes].to_csv(index=False))


def read_metrics(path: Path) -> pd.DataFrame:
    try:
        return pd.read_csv(path)
    except FileNotFoundError:
        raise RunFolderError(f"no metrics file at {path}") from None
    except (pd.errors.ParserError, pd.errors.EmptyDataError) as err:
        raise RunFolderError(f"{path} is not a readable metrics table: {err}") from None


class RunFolder:
    def __init__(self, root: str | Path):
        self.root = Path(root)

    config = property(lambda self: self.root / "config.yaml")
    metrics = property(lambda self: self.root / "metrics.csv")
    checkpoint = property(lambda self: self.root / "checkpoint.pt")
    model = property(lambda self: self.root / "model.pt")
    summary = property(lambda self: self.root / "train_summary.json")
    candidates = property(lambda self: self.root / "candidates")  # training.validation: networks to choose from
    validation = property(lambda self: self.root / "validation.csv")  # each candidate's validation scores
    last_model = property(lambda self: self.root / "model_last.pt")  # the last network, where model.pt was chosen
    model_validation = property(lambda self: self.root / "model_validation.json")  # model.pt on further seeds

    def candidate(self, episodes: int) -> Path:
        return self.candidates / f"episode_{episodes:06d}.pt"

    def write_config(self, agent: AgentConfig, env: EnvConfig) -> None:
        data = {"agent": agent.model_dump(mode="json"), "env": env.model_dump(mode="json")}
        body = yaml.safe_dump(data, sort_keys=False)
        atomic_write_text(self.config, f"{CONFIG_DIGEST_PREFIX}{_digest(body)}\n{body}")

    def read_config(self) -> tuple[AgentConfig, EnvConfig]:
        if not self.config.exists():
            raise RunFolderError(f"{self.root} is not a run folder: {self.config.name} is missing")
        try:
            text = self.config.read_text()
            first, _, body = text.partition("\n")
            # A missing key would silently take its default (a config cut at `vehicles: 3` is a 3-car road),
            # so the file carries a digest of itself; files of versions before it have none and are read as is.
            if first.startswith(CONFIG_DIGEST_PREFIX) and first.removeprefix(CONFIG_DIGEST_PREFIX) != _digest(body):
                raise RunFolderError(f"{self.config} was cut short or edited after the run wrote it (its digest, "
                                     "the first line, does not match): restore it, or delete that line to take "
                                     "the file as it is")
            data = yaml.safe_load(text)
            return AgentConfig.model_validate(data["agent"]), EnvConfig.model_validate(data["env"])
        except (yaml.YAMLError, UnicodeDecodeError, KeyError, TypeError, ValidationError) as err:
            first = str(err).splitlines()[0] if str(err) else type(err).__name__
            raise RunFolderError(f"{self.config} is not a run configuration this version can read: {first}") from None

    def holds_run_of(self, agent: AgentConfig, env: EnvConfig) -> bool:
        """Whether this folder's run is of ``agent`` in ``env``, up to what a resume may change
        (:data:`RESUMABLE_TRAINING_KEYS`: how long it trains, how often it checkpoints, what it logs)."""
        return not self.changed_keys(agent, env)

    def changed_keys(self, agent: AgentConfig, env: EnvConfig) -> list[str]:
        """The dotted keys in which ``agent`` and ``env`` differ from this folder's run, leaving out those a
        resume may change: a changed agent count, learning rate or road is another run, not a continuation."""
        saved_agent, saved_env = self.read_config()
        free = dict.fromkeys(RESUMABLE_TRAINING_KEYS)
        given = agent.model_copy(update={"training": agent.training.model_copy(update={
            k: getattr(saved_agent.training, k) for k in free})})
        return (_differences(saved_agent.model_dump(mode="json"), given.model_dump(mode="json"), "")
                + _differences(saved_env.model_dump(mode="json"), env.model_dump(mode="json"), "env."))

    # ------------------------------------------------------------------ state and lock
    @property
    def state(self) -> str:
        """``new`` (nothing there), ``created`` (started, never checkpointed: nothing to resume),
        ``checkpointed`` (resumable) or ``finished`` (train_summary.json written)."""
        if self.summary.exists():
            return "finished"
        if self.checkpoint.exists():
            return "checkpointed"
        return "created" if self.config.exists() or self.metrics.exists() else "new"

    def clear(self) -> None:
        """Forget a run: its config, metrics, logs, checkpoint, models, candidates and summary (evaluations stay)."""
        for path in (self.summary, self.checkpoint, self.model, self.last_model, self.validation,
                     self.model_validation, self.metrics, self.config):
            path.unlink(missing_ok=True)
        for folder in (self.root / "logs", self.candidates):
            shutil.rmtree(folder, ignore_errors=True)

    @contextlib.contextmanager
    def lock(self, activity: str = "training"):
        """Held while a process trains (or selects a model) into this folder: a second one fails at once,
        naming it."""
        try:
            with exclusive_folder(self.root, activity):
                yield self
        except FolderInUseError as err:
            raise RunFolderError(str(err)) from None

    def load(self, path: Path) -> dict:
        import torch

        try:
            return torch.load(path, weights_only=False, map_location="cpu")  # a GPU run's files load anywhere
        except FileNotFoundError:
            raise RunFolderError(f"{path} does not exist") from None
        except Exception as err:  # a foreign or damaged file
            raise RunFolderError(f"{path} is not a readable checkpoint: {err}") from None
