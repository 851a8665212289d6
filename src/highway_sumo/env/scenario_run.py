"""One critical-scenario sample played by a policy, and judged on the scenario's criteria.

Shared by the ``scenarios`` command (evaluation/scenarios.py) and model selection
(training/selection.py), so that a candidate is scored exactly as it is later tested.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Callable

import numpy as np

from highway_sumo.config import EnvConfig
from highway_sumo.env.episode import run_episode
from highway_sumo.env.highway_env import HighwaySumoEnv
from highway_sumo.env.scenarios import ConcreteScenario, Criteria, scenario_config

Policy = Callable[[np.ndarray, dict], int]


def judge(criteria: Criteria, row: dict) -> list[str]:
    """The criteria ``row`` (one sample's measures) violates; empty: it passes."""
    reasons = []
    if criteria.collision and row["collision"]:
        reasons.append(f"collision ({row['collision_type']} with {row['collision_partner']}, fault {row['fault']})")
    checks = [("min_ttc_s", "min_ttc_s", "<", "time to collision {:.2f} s below {:g} s"),
              ("min_gap_m", "min_gap_m", "<", "gap {:.2f} m below {:g} m"),
              ("max_forced_braking_mps2", "forced_braking_mps2", ">", "forced braking {:.2f} m/s2 above {:g}"),
              ("max_ego_braking_mps2", "ego_max_braking_mps2", ">", "ego braking {:.2f} m/s2 above {:g}"),
              ("min_progress_m", "distance", "<", "progress {:.1f} m below {:g} m")]
    for key, measure, op, text in checks:
        bar = getattr(criteria, key)
        if bar is None or (row["collision"] and measure in ("min_ttc_s", "min_gap_m")):
            continue  # a collision is reported once, as a collision
        value = row[measure]
        if (value < bar) if op == "<" else (value > bar):
            reasons.append(text.format(value, bar))
    return reasons


def play_sample(act: Policy, concrete: ConcreteScenario, base: EnvConfig | None = None,
                overrides: dict | None = None, fcd: Path | None = None) -> dict:
    """One episode of ``act`` in ``concrete``, with ``base``'s observation and controller (default the
    paper's) and ``overrides`` (the reference drives through ``ego.driver``): its measures, verdict
    and reasons as one row."""
    config = scenario_config(base or EnvConfig(), concrete, **(overrides or {}))
    env = HighwaySumoEnv(config, fcd_output=fcd, measure_safety=True)
    try:
        summary, infos = run_episode(env, act, concrete.seed)
    finally:
        env.close()
    safety = infos[-1]["safety"]
    row = {"scenario": concrete.name, "family": concrete.family, "sample": concrete.index, "seed": concrete.seed,
           "collision": summary["collision"], "collision_type": summary["collision_type"],
           "collision_partner": summary["collision_partner"], "fault": safety["fault"],
           "min_ttc_s": safety["min_ttc_s"], "min_gap_m": safety["min_gap_m"],
           "ego_max_braking_mps2": safety["ego_max_braking_mps2"],
           "forced_braking_mps2": safety["forced_braking_mps2"], "distance": summary["distance"],
           "mean_speed": summary["mean_speed"], "lane_changes": summary["lane_changes"],
           "parameters": json.dumps(concrete.parameters, sort_keys=True)}
    reasons = judge(concrete.criteria, row)
    return {**row, "passed": not reasons, "reasons": "; ".join(reasons)}
