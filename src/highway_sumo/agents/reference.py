"""Fixed policies: the paper's reference model, R157's competent driver, and two baselines (always
IDLE, uniformly random).

The reference model is the ego driven by IDM + MOBIL with the traffic's parameters (paper Fig. 3).
Its upper level lives in the simulation (sim/simulation.py, ``ego.driver: reference``) because IDM
acts at every 20 Hz step, not once a second; through the environment it is then a policy whose
action is ignored, and ``info["action"]`` records the meta-action matching what it did.
"""

from __future__ import annotations

from typing import Callable

import numpy as np

from highway_sumo.env.actions import MetaAction

Policy = Callable[[np.ndarray, dict], int]

REFERENCE_OVERRIDES = {"ego.driver": "reference"}
COMPETENT_OVERRIDES = {"ego.driver": "competent"}  # UN R157's careful and competent driver (sim/ego_driver.py)
FIXED_POLICIES = ("reference", "competent", "idle", "random")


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
    raise ValueError(f"unknown policy {name!r}: one of {', '.join(FIXED_POLICIES)}")


