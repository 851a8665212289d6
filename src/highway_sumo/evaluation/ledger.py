"""The ledger of confirmatory evaluations: every use of the confirmatory seeds, one CSV row each.

A row: the date, the policy, a hash of its configuration (the run's ``config.yaml`` and network
file, or the fixed policy's name), what was run (``evaluate`` or ``scenarios``), the seed or sample
range, and the number of episodes. The ledger is committed under ``docs/results/`` so that anyone
can see how often the confirmatory range has been looked at, and by what.
"""

from __future__ import annotations

import datetime
import hashlib
import os
from pathlib import Path

import pandas as pd

from highway_sumo.errors import ArgumentError, ConfigError, HighwaySumoError
from highway_sumo.evaluation.policy import PolicySpec
from highway_sumo.files import atomic_write_text, ensure_writable

DEFAULT_LEDGER = Path("docs/results/confirmatory_ledger.csv")
COLUMNS = ["date", "policy", "config_hash", "command", "range", "episodes", "result"]


def config_hash(spec: PolicySpec) -> str:
    """sha256 (first 16 hex digits) of a run's config.yaml and network file, or of an SB3 model's zip; a fixed
    policy's name."""
    if spec.fixed is not None:
        return spec.fixed
    digest = hashlib.sha256()
    for path in (spec.sb3,) if spec.sb3 is not None else (spec.run / "config.yaml", spec.run / spec.model):
        digest.update(path.read_bytes())
    return digest.hexdigest()[:16]


def check(ledger: str | Path) -> Path:
    """The ledger a confirmatory run will record in, checked before the run looks at anything: a CSV file
    (a new one, or one with the ledger's columns) in a folder that exists and can be written; the default
    path only where this folder holds ``docs/results`` (it is relative to the working directory)."""
    path = Path(ledger)
    if path == DEFAULT_LEDGER and not path.parent.is_dir():
        raise ConfigError(f"the default ledger {DEFAULT_LEDGER} is relative to the working directory, and "
                          f"{Path.cwd()} has no {DEFAULT_LEDGER.parent}: run from the repository's root or name "
                          "the ledger")
    if path.is_dir():
        raise ArgumentError("ledger", path, "is a folder: name the ledger's CSV file")
    if path.suffix != ".csv":
        raise ArgumentError("ledger", path, "the ledger is a .csv file")
    if path.parent.exists() and not path.parent.is_dir():
        raise ArgumentError("ledger", path, f"{path.parent} is a file, not a folder")
    if not path.parent.is_dir():
        raise ArgumentError("ledger", path, f"the folder {path.parent} does not exist (a ledger is not created "
                            "in a new folder by accident: make it first)")
    if path.exists():
        try:
            columns = list(pd.read_csv(path, nrows=0).columns)
        except (pd.errors.ParserError, UnicodeDecodeError, pd.errors.EmptyDataError) as err:
            raise ArgumentError("ledger", path, f"not a ledger CSV ({err})") from None
        if columns != COLUMNS:
            raise ArgumentError("ledger", path, f"has the columns {columns}, not the ledger's {COLUMNS}")
    try:
        ensure_writable(path.parent)
    except HighwaySumoError as err:
        raise ArgumentError("ledger", path, str(err)) from None
    if path.exists() and not os.access(path, os.W_OK):
        raise ArgumentError("ledger", path, "cannot be written")
    return path


def record(ledger: str | Path, spec: PolicySpec, command: str, first: int, last: int, episodes: int,
           result: str) -> Path:
    """Append one row (the ledger is rewritten whole, atomically, so a kill leaves it readable)."""
    path = check(ledger)
    table = pd.read_csv(path) if path.exists() else pd.DataFrame(columns=COLUMNS)
    row = {"date": datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC"),
           "policy": str(spec.fixed or spec.run or spec.sb3), "config_hash": config_hash(spec), "command": command,
           "range": f"{first}..{last}", "episodes": episodes, "result": result}
    table = pd.concat([table, pd.DataFrame([row])], ignore_index=True)
    atomic_write_text(path, table.to_csv(index=False))
    return path
