"""UN R157's minimum following distance (5.2.3.3), the measure both judges read: the random-traffic judge of the
benchmark tasks (episode_judge.py) and the critical scenarios' (samples.py).

R157 sets a minimum time gap by speed (``R157_TIME_GAP``, linear in between, 1.6 s from 60 km/h on, as amended
for speeds up to 130 km/h) and allows the gap to be short for a while when others make it so (a car cutting in,
a leader braking), as long as the ALKS readjusts. So a decision counts as *short* when the gap is below R157's
and the ego is not opening it (its time gap no larger than at the decision before); the share of short
decisions over those where the ego moves is what the judges bound.
"""

from __future__ import annotations

import math

import numpy as np

# UN R157 5.2.3.3, the table of the minimum following distance: (speed km/h, minimum time gap s).
R157_TIME_GAP = ((7.2, 1.0), (10.0, 1.1), (20.0, 1.2), (30.0, 1.3), (40.0, 1.4), (50.0, 1.5), (60.0, 1.6))
MOVING_MPS = 2.0  # R157's table starts at 7.2 km/h: a car slower than this is not judged on its gap


def r157_time_gap_s(speed_mps: float) -> float:
    """R157's minimum time gap at ``speed_mps`` (the table linearly, its ends held beyond it)."""
    kmh = [k for k, _ in R157_TIME_GAP]
    return float(np.interp(speed_mps * 3.6, kmh, [t for _, t in R157_TIME_GAP]))


def short_gap_share(infos: list[dict]) -> float:
    """The share of the moving decisions (``infos[1:]``) at which the ego follows closer than R157's minimum
    following distance without opening the gap."""
    moving = short = 0
    previous = math.inf
    for info in infos[1:]:
        gap = info["time_headway_s"]
        if info["speed"] >= MOVING_MPS:
            moving += 1
            short += int(gap < r157_time_gap_s(info["speed"]) and gap <= previous + 1e-9)
        previous = gap
    return short / moving if moving else 0.0
