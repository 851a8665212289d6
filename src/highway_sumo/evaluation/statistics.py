"""Intervals for test results, with the training seed as the unit of replication.

- Means get two 95% intervals: a Student-t interval over all episodes pooled, and a hierarchical
  bootstrap (resample the seeds, then the episodes within each drawn seed), which is the one the
  report's verdicts use: it is as wide as the spread between seeds, not only between episodes.
- Rates (collisions) get a Wilson score interval over the pooled episodes, never [0, 0] or
  [1, 1] from a handful of them.
- Speed is also summarised over collision-free episodes alone: a crashed episode keeps the
  high speed of its first seconds, so its mean speed says nothing about driving faster.
"""

from __future__ import annotations

from typing import Sequence

import numpy as np
import pandas as pd
from scipy import stats

BOOTSTRAP_RESAMPLES = 4000
BOOTSTRAP_SEED = 0  # fixed: the same files give the same report
RATE_METRICS = ("collision", "passed")  # shares of episodes: Wilson intervals
SAFE_SPEED = "mean_speed_collision_free"


def short_number(x: float) -> str:
    """Three significant digits, but whole metres rather than 2.12e+03."""
    return f"{x:.0f}" if abs(x) >= 1000 else f"{x:.3g}"


def t_interval(x: np.ndarray) -> tuple[float, float]:
    n = len(x)
    if n < 2:
        return float("nan"), float("nan")
    half = float(stats.t.ppf(0.975, n - 1) * np.std(x, ddof=1) / np.sqrt(n))
    mean = float(np.mean(x))
    return mean - half, mean + half


def with_t_interval(values: np.ndarray, digits: int) -> str:
    """``mean [low, high]`` of ``values`` with their 95 % t-interval, each to ``digits`` decimals."""
    low, high = t_interval(values)
    return f"{values.mean():.{digits}f} [{low:.{digits}f}, {high:.{digits}f}]"


def wilson_interval(successes: int, n: int) -> tuple[float, float]:
    if n == 0:
        return float("nan"), float("nan")
    ci = stats.binomtest(int(successes), int(n)).proportion_ci(confidence_level=0.95, method="wilson")
    return float(ci.low), float(ci.high)


def hierarchical_bootstrap(groups: Sequence[np.ndarray], resamples: int = BOOTSTRAP_RESAMPLES,
                           seed: int = BOOTSTRAP_SEED) -> tuple[float, float]:
    """95% percentile interval of the grand mean: seeds drawn with replacement, then episodes
    within each drawn seed. One group reduces to the plain episode bootstrap."""
    groups = [np.asarray(g, dtype=float) for g in groups if len(g)]
    if not groups or sum(len(g) for g in groups) < 2:
        return float("nan"), float("nan")
    rng = np.random.default_rng(seed)
    g = len(groups)
    picked = rng.integers(g, size=(resamples, g))  # slot j of resample r holds seed picked[r, j]
    # for every seed, an independent episode resample for each (resample, slot)
    inner = np.stack([rng.choice(x, size=(resamples, g, len(x))).mean(axis=2) for x in groups])
    means = inner[picked, np.arange(resamples)[:, None], np.arange(g)[None, :]].mean(axis=1)
    low, high = np.percentile(means, [2.5, 97.5])
    return float(low), float(high)


def summarise(per_seed: Sequence[pd.DataFrame], metrics: Sequence[str]) -> pd.DataFrame:
    """One row per metric: the pooled mean, its intervals, and the per-seed means.

    ``per_seed``: the evaluation episodes of each training seed (one frame for the reference).
    Columns: metric, mean, ci95_low, ci95_high (Wilson for rates, hierarchical bootstrap otherwise),
    t_low, t_high (pooled Student-t), n (episodes), seeds, per_seed (means, ';'-separated).
    """
    rows = []
    for metric in [*metrics, SAFE_SPEED]:
        if metric == SAFE_SPEED:
            groups = [t.loc[~t["collision"].astype(bool), "mean_speed"].to_numpy(float) for t in per_seed]
        else:
            groups = [t[metric].astype(float).to_numpy() for t in per_seed]
        pooled = np.concatenate(groups) if groups else np.array([])
        mean = float(pooled.mean()) if len(pooled) else float("nan")
        if metric in RATE_METRICS:
            low, high = wilson_interval(int(pooled.sum()), len(pooled))
        else:
            low, high = hierarchical_bootstrap(groups)
        t_low, t_high = t_interval(pooled)
        if len(pooled) and pooled.min() >= 0:  # a distance, a speed, a count: never below zero
            t_low, low = max(t_low, 0.0), max(low, 0.0)
        seed_means = ";".join(f"{g.mean():.4g}" if len(g) else "nan" for g in groups)
        rows.append({"metric": metric, "mean": mean, "ci95_low": low, "ci95_high": high, "t_low": t_low,
                     "t_high": t_high, "n": len(pooled), "seeds": len(groups), "per_seed": seed_means})
    return pd.DataFrame(rows)
