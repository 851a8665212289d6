"""One critical-scenario sample played by a policy, and judged on the scenario's criteria.

Shared by the ``scenarios`` command (evaluation/scenarios.py, through runner.py) and model selection
(training/selection.py), so that a candidate is scored exactly as it is later tested.

A sample is judged against what UN R157's careful and competent driver (``ego.driver: competent``,
sim/ego_driver.py) makes of the very same sample, its *baseline*: the progress it makes, the braking
it asks of the car behind it and the rear time to collision it leaves are what the sample forces on a
driver that keeps its lane, so a driver that stops or crawls without cause fails, and a queue that
stops everyone fails nobody. Where the competent driver collides, no driver that brakes in its lane
avoids the collision: the sample is marked ``avoidable: False``.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from highway_sumo.agents.reference import COMPETENT_OVERRIDES
from highway_sumo.config import EnvConfig
from highway_sumo.env.actions import Policy
from highway_sumo.env.highway_env import HighwaySumoEnv
from highway_sumo.env.scenarios import ConcreteScenario, Criteria, scenario_config
from highway_sumo.rollout.episode import run_episode
from highway_sumo.rollout.following_distance import short_gap_share
# What the baseline row contributes to a judged row, under these names.
BASELINE_COLUMNS = {"distance": "competent_distance", "rear_braking_mps2": "competent_rear_braking_mps2",
                    "min_rear_ttc_s": "competent_min_rear_ttc_s", "collision": "competent_collision"}


def baseline_of(row: dict) -> dict:
    """The competent driver's measures that a judged row carries (its ``competent_*`` columns)."""
    return {key: row[name] for key, name in BASELINE_COLUMNS.items()}


@dataclass(frozen=True)
class Violation:
    criterion: str  # the Criteria key
    kind: str  # "safety", "progress" or "comfort"
    text: str


def violations(criteria: Criteria, row: dict, baseline: dict) -> list[Violation]:
    """The criteria ``row`` (one sample's measures) violates; empty: it passes. ``baseline`` is the competent
    driver's row of the same sample, against which progress and the traffic behind are judged (where the
    competent driver collided, progress against its distance to the collision, and the traffic behind not:
    the sample holds a hazard that no driver braking in its lane stops for in time)."""
    found = []
    if criteria.collision and row["collision"]:
        found.append(Violation("collision", "safety", f"collision ({row['collision_type']} with "
                               f"{row['collision_partner']}, fault {row['fault']})"))
    checks = [("min_ttc_s", "safety", "min_ttc_s", "<", "time to collision {:.2f} s below {:g} s"),
              ("min_gap_m", "safety", "min_gap_m", "<", "gap {:.2f} m below {:g} m"),
              ("max_forced_braking_mps2", "safety", "forced_braking_mps2", ">", "forced braking {:.2f} m/s2 above {:g}"),
              ("max_ego_braking_mps2", "safety", "ego_max_braking_mps2", ">", "ego braking {:.2f} m/s2 above {:g}"),
              ("min_progress_m", "progress", "distance", "<", "progress {:.1f} m below {:g} m"),
              ("max_lane_changes", "comfort", "lane_changes", ">", "{:d} lane changes, more than {:d}"),
              ("max_jerk_mps3", "comfort", "max_jerk_mps3", ">", "jerk {:.1f} m/s3 above {:g}"),
              ("max_short_gap_share", "safety", "short_gap_share", ">",
               "{:.0%} of the time closer than R157's following distance, more than {:.0%}")]
    for key, kind, measure, op, text in checks:
        bar = getattr(criteria, key)
        if bar is None or (row["collision"] and measure in ("min_ttc_s", "min_gap_m", "distance")):
            continue  # a collision is reported once, as a collision
        value = row[measure]
        if (value < bar) if op == "<" else (value > bar):
            found.append(Violation(key, kind, text.format(value, bar)))
    ratio = criteria.min_progress_ratio
    if ratio is not None and not row["collision"] and row["distance"] < ratio * baseline["distance"]:
        found.append(Violation("min_progress_ratio", "progress", f"progress {row['distance']:.1f} m below {ratio:g} x "
                               f"the competent driver's {baseline['distance']:.1f} m"))
    if baseline["collision"]:
        return found  # a hazard no driver brakes for in time in its lane: braking hard for it has a cause
    bar = criteria.max_rear_braking_mps2
    if bar is not None and row["rear_braking_mps2"] > max(bar, baseline["rear_braking_mps2"]):
        found.append(Violation("max_rear_braking_mps2", "safety", f"braking asked of the car behind "
                               f"{row['rear_braking_mps2']:.2f} m/s2 above {bar:g} (the competent driver's: "
                               f"{baseline['rear_braking_mps2']:.2f})"))
    bar = criteria.min_rear_ttc_s
    if bar is not None and row["min_rear_ttc_s"] < min(bar, baseline["min_rear_ttc_s"]):
        found.append(Violation("min_rear_ttc_s", "safety", f"rear time to collision {row['min_rear_ttc_s']:.2f} s "
                               f"below {bar:g} s (the competent driver's: {baseline['min_rear_ttc_s']:.2f})"))
    return found


def judge(criteria: Criteria, row: dict, baseline: dict) -> list[str]:
    """What :func:`violations` finds, as text."""
    return [v.text for v in violations(criteria, row, baseline)]


def measure_sample(act: Policy, concrete: ConcreteScenario, base: EnvConfig | None = None,
                   overrides: dict | None = None, fcd: Path | None = None) -> dict:
    """One episode of ``act`` in ``concrete``, with ``base``'s observation and controller (default the
    paper's) and ``overrides`` (the reference drives through ``ego.driver``): its measures as one row,
    not judged."""
    config = scenario_config(base or EnvConfig(), concrete, **(overrides or {}))
    env = HighwaySumoEnv(config, fcd_output=fcd, measure_safety=True)
    try:
        summary, infos = run_episode(env, act, concrete.seed)
    finally:
        env.close()
    safety = infos[-1]["safety"]
    minutes = max(summary["steps"], 1) * config.simulation.policy_period_s / 60.0
    return {"scenario": concrete.name, "family": concrete.family, "sample": concrete.index, "seed": concrete.seed,
            "collision": summary["collision"], "collision_type": summary["collision_type"],
            "collision_partner": summary["collision_partner"], "fault": safety["fault"],
            "min_ttc_s": safety["min_ttc_s"], "min_gap_m": safety["min_gap_m"],
            "ego_max_braking_mps2": safety["ego_max_braking_mps2"],
            "forced_braking_mps2": safety["forced_braking_mps2"], "rear_braking_mps2": safety["rear_braking_mps2"],
            "min_rear_ttc_s": safety["min_rear_ttc_s"], "max_jerk_mps3": safety["max_jerk_mps3"],
            "distance": summary["distance"], "mean_speed": summary["mean_speed"],
            "lane_changes": summary["lane_changes"], "lane_changes_per_min": summary["lane_changes"] / minutes,
            "short_gap_share": short_gap_share(infos),
            "parameters": json.dumps(concrete.parameters, sort_keys=True)}


def competent_baseline(concrete: ConcreteScenario, competent: dict | None = None) -> dict:
    """The calibrated competent driver's measures on ``concrete``: the baseline it is judged against
    (``competent``: overrides of its ``competent_driver`` keys, for the verdicts' sensitivity to them)."""
    extra = {f"competent_driver.{key}": value for key, value in (competent or {}).items()}
    return measure_sample(lambda obs, info: 1, concrete, None, {**COMPETENT_OVERRIDES, **extra})


def verdict(row: dict, concrete: ConcreteScenario, baseline: dict) -> dict:
    """``row`` with the baseline's measures, whether the competent driver avoided a collision, and the verdict."""
    mine = {name: baseline[key] for key, name in BASELINE_COLUMNS.items()}
    progress = row["distance"] / baseline["distance"] if baseline["distance"] > 0 else float("inf")
    return {**row, **mine, "progress_ratio": progress, "avoidable": not baseline["collision"],
            **judged(violations(concrete.criteria, row, baseline))}


def judged(found: list[Violation]) -> dict:
    """The verdict columns of a sample's row from the criteria it violates."""
    kinds = {v.kind for v in found}
    return {"passed": not found, "failed_safety": "safety" in kinds, "failed_progress": "progress" in kinds,
            "failed_comfort": "comfort" in kinds, "failed_criteria": ";".join(v.criterion for v in found),
            "reasons": "; ".join(v.text for v in found)}


def play_sample(act: Policy, concrete: ConcreteScenario, base: EnvConfig | None = None,
                overrides: dict | None = None, fcd: Path | None = None, baseline: dict | None = None) -> dict:
    """``act`` on ``concrete``, measured and judged: its measures, the competent driver's (``baseline``, its
    :func:`competent_baseline` of the sample; played here when not given), the verdict and the reasons."""
    row = measure_sample(act, concrete, base, overrides, fcd)
    return verdict(row, concrete, baseline if baseline is not None else competent_baseline(concrete))
