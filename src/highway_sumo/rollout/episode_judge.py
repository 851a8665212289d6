"""The random-traffic judge: every episode of a benchmark task judged on the critical scenarios' terms.

An episode played with ``measure_safety`` carries the safety record of sim/safety.py in its last info
(time to collision ahead and behind, the braking forced on a new follower and asked of the car behind,
jerk) and, at every decision, the time gap to the leader. The task's ``judge`` (config/task.py) sets the
bars. A driver that is faster only because others brake hard for it fails here, so it is not faster.

The traffic behind is judged as the critical scenarios judge it against the competent driver, here against
the reference model (IDM + MOBIL, the traffic's own driver) on the same seed, its *baseline*: in a
congested merge or lane drop the cars behind brake hard whoever drives, so the braking asked of the car
behind fails only above both the bar and the reference's, and the rear time to collision only below both.
The braking forced on a new follower by a lane change is R157's absolute bound (5.2.5). Progress is judged
against the reference's too: standing on a ramp, or crawling on a free road, makes less than
``min_progress_ratio`` of its progress and fails.

UN R157's minimum following distance (rollout/following_distance.py) bounds the share of the moving time
the ego follows too close without opening the gap.
"""

from __future__ import annotations

from typing import Sequence

from highway_sumo.config import EnvConfig
from highway_sumo.config.task import JudgeConfig, TaskConfig
from highway_sumo.rollout.following_distance import short_gap_share
from highway_sumo.rollout.samples import Violation, judged

def progress(task: TaskConfig, summary: dict, period_s: float) -> float:
    """The task's progress of one episode (config/task.py's PROGRESS_UNITS): higher is better."""
    if task.progress == "distance":
        return float(summary["distance"])
    if summary["arrived"]:  # route_speed: its way to the destination over the time it took
        return float(summary["distance"]) / max(summary["steps"] * period_s, period_s)
    return float(summary["distance"]) / task.episode_s  # counted as standing where it ended


def measures(summary: dict, infos: list[dict], period_s: float) -> dict:
    """What the judge reads of one episode: its safety record, lane changes a minute and the R157 share."""
    safety = infos[-1].get("safety")
    if safety is None:
        raise ValueError("the episode was played without measure_safety: the judge has nothing to read")
    minutes = max(summary["steps"], 1) * period_s / 60.0
    return {"min_ttc_s": safety["min_ttc_s"], "min_gap_m": safety["min_gap_m"],
            "forced_braking_mps2": safety["forced_braking_mps2"], "rear_braking_mps2": safety["rear_braking_mps2"],
            "min_rear_ttc_s": safety["min_rear_ttc_s"], "max_jerk_mps3": safety["max_jerk_mps3"],
            "fault": safety["fault"], "lane_changes_per_min": summary["lane_changes"] / minutes,
            "short_gap_share": short_gap_share(infos)}


BASELINE_MEASURES = ("rear_braking_mps2", "min_rear_ttc_s")  # the reference's measures that move the bars


def violations(judge: JudgeConfig, summary: dict, measured: dict, baseline: dict | None = None) -> list[Violation]:
    """The criteria an episode violates; ``baseline``: the reference's measures on the same seed (None: the
    bars alone)."""
    found = []
    if judge.collision and summary["collision"]:
        found.append(Violation("collision", "safety", f"collision ({summary['collision_type']} with "
                               f"{summary['collision_partner']}, fault {measured['fault']})"))
    if judge.stranding and summary["stranded"]:
        found.append(Violation("stranding", "progress", "stranded at a lane's end off its route"))
    checks = [("min_ttc_s", "safety", "min_ttc_s", "<", "time to collision {:.2f} s below {:g} s"),
              ("min_gap_m", "safety", "min_gap_m", "<", "gap {:.2f} m below {:g} m"),
              ("max_forced_braking_mps2", "safety", "forced_braking_mps2", ">",
               "forced braking {:.2f} m/s2 above {:g}"),
              ("max_rear_braking_mps2", "safety", "rear_braking_mps2", ">",
               "braking asked of the car behind {:.2f} m/s2 above {:g}"),
              ("min_rear_ttc_s", "safety", "min_rear_ttc_s", "<", "rear time to collision {:.2f} s below {:g} s"),
              ("max_short_gap_share", "safety", "short_gap_share", ">",
               "{:.0%} of the time closer than R157's following distance, more than {:.0%}"),
              ("max_lane_changes_per_min", "comfort", "lane_changes_per_min", ">",
               "{:.1f} lane changes a minute, more than {:g}"),
              ("max_jerk_mps3", "comfort", "max_jerk_mps3", ">", "jerk {:.1f} m/s3 above {:g}")]
    for key, kind, measure, op, text in checks:
        bar = getattr(judge, key)
        if bar is None or (summary["collision"] and measure in ("min_ttc_s", "min_gap_m")):
            continue  # a collision is reported once, as a collision
        if baseline is not None and measure in BASELINE_MEASURES:  # what the traffic forces on its own driver
            bar = max(bar, baseline[measure]) if op == ">" else min(bar, baseline[measure])
            text = text.replace("{:g}", "{:.2f} (the bar or the reference's)")
        value = measured[measure]
        if (value < bar) if op == "<" else (value > bar):
            found.append(Violation(key, kind, text.format(value, bar)))
    ratio = judge.min_progress_ratio
    if ratio is not None and baseline is not None and not summary["collision"] and not summary["stranded"] \
            and measured["progress"] < ratio * baseline["progress"]:
        found.append(Violation("min_progress_ratio", "progress", f"progress {measured['progress']:.1f} below {ratio:g} "
                               f"x the reference's {baseline['progress']:.1f} on the same seed"))
    return found


def judge_episode(task: TaskConfig, summary: dict, infos: list[dict], period_s: float,
                  baseline: dict | None = None) -> dict:
    """One episode's progress, measures and verdict (``passed``, ``reasons`` ...) as columns of its row;
    ``baseline``: :func:`baseline_of` the reference's episode of the same seed."""
    measured = {"progress": progress(task, summary, period_s), **measures(summary, infos, period_s)}
    return {**measured, **judged(violations(task.judge, summary, measured, baseline))}


def baseline_of(task: TaskConfig, summary: dict, infos: list[dict], period_s: float) -> dict:
    """What the reference's episode of a seed lends the judge of every other driver's episode of that seed: its
    progress and the measures of the traffic behind it."""
    measured = measures(summary, infos, period_s)
    return {"progress": progress(task, summary, period_s), **{key: measured[key] for key in BASELINE_MEASURES}}


def _reference_act(obs, info) -> int:
    return 1  # the reference drives through ego.driver; the action is ignored


def reference_baselines(task: TaskConfig, env: EnvConfig, seeds: Sequence[int], workers: int, bar) -> list[dict]:
    """:func:`baseline_of` the reference's episode of each of ``seeds`` on ``task`` (``workers`` processes)."""
    from highway_sumo.agents.reference import REFERENCE_OVERRIDES
    from highway_sumo.rollout import runner

    played = runner.episodes(_make_reference, env, dict(REFERENCE_OVERRIDES), seeds, None, workers, bar,
                             _reference_act, measure_safety=True)
    return [baseline_of(task, summary, infos, env.simulation.policy_period_s) for summary, infos in played]


def _make_reference():
    return _reference_act
