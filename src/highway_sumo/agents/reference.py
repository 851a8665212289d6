"""Fixed policies: the paper's reference model, R157's competent driver, and the degenerate drivers
that every verdict is checked against (always IDLE, always braking, crawling, uniformly random).

The reference model is the ego driven by IDM + MOBIL with the traffic's parameters (paper Fig. 3).
Its upper level lives in the simulation (sim/simulation.py, ``ego.driver: reference``) because IDM
acts at every 20 Hz step, not once a second; through the environment it is then a policy whose
action is ignored, and ``info["action"]`` records the meta-action matching what it did.

The degenerate drivers are negative controls: a judge that any of them passes is broken.
``brake`` presses SLOWER every second on a speed grid down to 0 m/s, so it stops dead wherever it
is; ``crawl`` presses SLOWER on the paper's grid, so it settles at its lowest speed, 10 m/s, and
holds it in its lane; ``idle`` keeps its lane and start speed whatever happens; ``random`` acts
uniformly at random.
"""

from __future__ import annotations

from typing import Callable

import numpy as np

from highway_sumo.env.actions import MetaAction
from highway_sumo.env.scenario_run import COMPETENT_OVERRIDES

Policy = Callable[[np.ndarray, dict], int]

REFERENCE_OVERRIDES = {"ego.driver": "reference"}
BRAKING_GRID_MPS = (0.0, 5.0, 10.0, 15.0, 20.0, 25.0, 30.0, 35.0, 40.0)  # brake's: down to a standstill
FIXED_POLICIES = ("reference", "competent", "idle", "random", "brake", "crawl")
DEGENERATE_POLICIES = ("idle", "random", "brake", "crawl")


def fixed_policy(name: str, seed: int) -> tuple[Policy, dict]:
    """A policy by name, with the env overrides it needs. ``reference`` lets IDM + MOBIL drive the ego."""
    if name == "reference":
        return (lambda obs, info: int(MetaAction.IDLE)), dict(REFERENCE_OVERRIDES)
    if name == "competent":
        return (lambda obs, info: int(MetaAction.IDLE)), dict(COMPETENT_OVERRIDES)
    if name == "idle":
        return (lambda obs, info: int(MetaAction.IDLE)), {}
    if name == "random":
        rng = np.random.default_rng(seed)
        return (lambda obs, info: int(rng.integers(len(MetaAction)))), {}
    if name == "brake":
        return (lambda obs, info: int(MetaAction.SLOWER)), {"ego.target_speeds_mps": BRAKING_GRID_MPS}
    if name == "crawl":
        return (lambda obs, info: int(MetaAction.SLOWER)), {}
    raise ValueError(f"unknown policy {name!r}: one of {', '.join(FIXED_POLICIES)}")
