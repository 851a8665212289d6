"""The paper's claims, checked against a study's numbers: pure functions of the tables.

A claim "a is higher than b" agrees only where the two 95 % intervals do not overlap; a quick run
judges none (report.py).
"""

from __future__ import annotations

import numpy as np
import pandas as pd

PAPER_TABLE_I = {"dqn": (8.0, 27.89), "ddqn": (6.0, 26.56)}  # training h, testing s
PAPER_STOPS_COLLIDING = {"reference": 1950, "dqn": 1700, "ddqn": 1300}


def stops_colliding(table: pd.DataFrame) -> int | None:
    """The episode after which no training episode collides any more (None: the last one collided)."""
    hits = np.flatnonzero(table["collision"].astype(bool).to_numpy())
    if len(hits) == 0:
        return 0
    last = int(hits[-1]) + 1
    return None if last == len(table) else last


def stops_per_method(curves: dict[str, list[pd.DataFrame]]) -> dict[str, list[int | None]]:
    """Per method, per seed: the training episode after which it stops colliding (Fig. 7)."""
    return {method: [stops_colliding(t) for t in tables] for method, tables in curves.items()}


def verdict(a: dict, b: dict) -> str:
    """'a is higher than b' holds when their 95% intervals do not overlap in a's favour."""
    if np.isnan(a["ci95_low"]) or np.isnan(b["ci95_low"]):
        return "not shown (too few episodes to compare)"
    if a["ci95_low"] > b["ci95_high"]:
        return "agrees"
    if a["ci95_high"] < b["ci95_low"]:
        return "does not agree (the opposite holds)"
    return "not shown (the 95% intervals overlap)"


def no_more_collisions(a: dict, b: dict) -> str:
    if a["mean"] <= b["mean"]:
        return "agrees"
    if a["ci95_low"] > b["ci95_high"]:
        return "does not agree"
    return "not shown (the 95% intervals overlap)"
