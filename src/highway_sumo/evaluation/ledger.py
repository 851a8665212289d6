"""The ledger of confirmatory evaluations: every use of the confirmatory seeds, one CSV row each.

A row: the date, the policy, a hash of its configuration (the run's ``config.yaml`` and network
file, or the fixed policy's name), what was run (``evaluate`` or ``scenarios``), the seed or sample
range, and the number of episodes. The ledger is committed under ``docs/results/`` so that anyone
can see how often the confirmatory range has been looked at, and by what.
"""

from __future__ import annotations

import datetime
import hashlib
from pathlib import Path

import pandas as pd

from highway_sumo.evaluation.policy import PolicySpec
from highway_sumo.training.run_files import atomic_write_text

DEFAULT_LEDGER = Path("docs/results/confirmatory_ledger.csv")
COLUMNS = ["date", "policy", "config_hash", "command", "range", "episodes", "result"]


def config_hash(spec: PolicySpec) -> str:
    """sha256 (first 16 hex digits) of a run's config.yaml and network file; a fixed policy's name."""
    if spec.fixed is not None:
        return spec.fixed
    digest = hashlib.sha256()
    for path in (spec.run / "config.yaml", spec.run / spec.model):
        digest.update(path.read_bytes())
    return digest.hexdigest()[:16]


def record(ledger: str | Path, spec: PolicySpec, command: str, first: int, last: int, episodes: int,
           result: str) -> Path:
    """Append one row (the ledger is rewritten whole, atomically, so a kill leaves it readable)."""
    path = Path(ledger)
    table = pd.read_csv(path) if path.exists() else pd.DataFrame(columns=COLUMNS)
    row = {"date": datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC"),
           "policy": str(spec.fixed or spec.run), "config_hash": config_hash(spec), "command": command,
           "range": f"{first}..{last}", "episodes": episodes, "result": result}
    table = pd.concat([table, pd.DataFrame([row])], ignore_index=True)
    atomic_write_text(path, table.to_csv(index=False))
    return path
