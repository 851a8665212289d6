"""One scorecard for any driver (``highway-sumo scorecard``): random traffic, every critical family under
the calibrated judge, and the driver against the baselines a learner must beat.

The drivers: the policy asked for, then ``reference`` (the paper's IDM + MOBIL), ``tuned_reference``
(the same with the ego's own tuned parameters), ``competent`` (UN R157's careful driver, in its lane)
and ``lookahead`` (the look-ahead planner: privileged, slow, a lower bound of the frontier), and "the layer
alone": ``idle_layer`` and ``timer_layer``, blind drivers on the driver study's safety layer. All drive the
same development test seeds of the paper scenario (from 1e9) and the same development samples of
every family; the baselines' results are kept in ``baselines_dir`` and reused by the next scorecard
with the same episodes and samples (the planner takes minutes).

Writes into ``out_dir``: ``scorecard.md`` (the page), ``scorecard.png`` (progress against safety: every
driver a point with its intervals), ``random_traffic.csv``, ``families.csv``, ``samples.csv`` and each
driver's evaluation tables under ``random/``.
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
from pathlib import Path
from typing import Sequence

import numpy as np
import pandas as pd

from highway_sumo import __version__
from highway_sumo.agents.reference import BASELINES

# beside the baselines: the safety layer under blind drivers (IDLE, and a lane change asked every 10 s), what a
# learned driver on that layer must add to (docs/results/driver/: a timer there is level with the learned ones)
LAYER_ALONE = ("idle_layer", "timer_layer")
COMPARED = (*BASELINES, *LAYER_ALONE)
from highway_sumo.config import PACKAGED_CONFIGS
from highway_sumo.env.scenarios import LogicalScenario, load_scenarios
from highway_sumo.errors import ArgumentError
from highway_sumo.evaluation.evaluate import evaluate
from highway_sumo.evaluation.policy import PolicySpec, load_policy
from highway_sumo.evaluation.scenarios import run_scenarios
from highway_sumo.evaluation.statistics import t_interval, wilson_interval
from highway_sumo.files import atomic_write_bytes, atomic_write_text, exclusive_folder
from highway_sumo.rollout.pool import check_workers
from highway_sumo.seeds import held_out_seeds

SHORT_HEADWAY_S = 1.0  # a time headway below this counts as following too close


def _name(policy: str | Path) -> str:
    return str(policy)


def random_traffic_row(name: str, episodes: pd.DataFrame, steps: pd.DataFrame) -> dict:
    """One driver's random-traffic measures with their 95 % intervals."""
    n = len(episodes)
    collisions = int(episodes["collision"].sum())
    low, high = wilson_interval(collisions, n)
    progress = episodes["distance"].to_numpy(dtype=float)
    p_low, p_high = t_interval(progress)
    p_low = max(p_low, 0.0)  # a distance: the t-interval's lower end is cut at zero
    changes = episodes["lane_changes"].to_numpy(dtype=float)
    c_low, c_high = t_interval(changes)
    c_low = max(c_low, 0.0)  # a count: the t-interval's lower end is cut at zero
    headway = steps["time_headway_s"].to_numpy(dtype=float)
    followed = headway[np.isfinite(headway)]
    return {"driver": name, "episodes": n, "progress_m": float(progress.mean()), "progress_low": p_low,
            "progress_high": p_high, "collisions": collisions, "collision_rate": collisions / n,
            "collision_low": low, "collision_high": high, "lane_changes": float(changes.mean()),
            "lane_changes_low": c_low, "lane_changes_high": c_high,
            "median_time_headway_s": float(np.median(followed)) if len(followed) else float("inf"),
            "short_headway_share": float((followed < SHORT_HEADWAY_S).sum() / max(len(headway), 1))}


def _random_traffic(policy: str | Path | PolicySpec, episodes: int, folder: Path,
                    progress: bool, workers: int) -> tuple[pd.DataFrame, pd.DataFrame]:
    evaluate(policy, episodes=episodes, out_dir=folder, progress=progress, workers=workers)
    return pd.read_csv(folder / "episodes.csv"), pd.read_csv(folder / "actions.csv")


def code_version() -> str:
    """The package's version and a digest of its source and shipped configs: a cache computed by other code
    is computed again."""
    digest = hashlib.sha256(__version__.encode())
    package = Path(__file__).resolve().parents[1]
    for path in sorted([*package.rglob("*.py"), *PACKAGED_CONFIGS.rglob("*.yaml")]):
        digest.update(str(path.relative_to(path.parents[1])).encode() + path.read_bytes())
    return f"{__version__}+{digest.hexdigest()[:16]}"


def _baselines_key(episodes: int, samples: int, scenarios: Sequence[LogicalScenario]) -> dict:
    """What the cached baselines depend on: the seeds, the samples, every family's own parameters (the
    contents of its file, not its name: a file of yours changed is computed again), the baselines and the
    code (their config files among it: a tuned reference tuned again is computed again)."""
    families = {s.name: hashlib.sha256(json.dumps(s.model_dump(mode="json"), sort_keys=True).encode()).hexdigest()[:16]
                for s in scenarios}
    return {"seeds": list(held_out_seeds(episodes, None, False)), "samples": samples, "families": families,
            "baselines": list(COMPARED), "code": code_version()}


def _cached_baselines(folder: Path, key: dict) -> bool:
    """Whether ``folder`` holds the baselines' results for these seeds, samples, families and code."""
    meta = folder / "baselines.json"
    try:
        return meta.exists() and json.loads(meta.read_text()) == key
    except (OSError, ValueError):  # a damaged cache is no cache
        return False


def scorecard(policy: str | Path, episodes: int = 50, samples: int = 20, out_dir: str | Path | None = None,
              baselines_dir: str | Path = "runs/scorecard_baselines", families: Sequence[str] | None = None,
              progress: bool = False, workers: int = 1) -> Path:
    """The scorecard of ``policy`` (a run folder or a fixed policy) into ``out_dir`` (default
    ``runs/scorecard_NAME``), its episodes and samples driven in ``workers`` processes; returns the folder.
    Every argument is checked before the first episode; the results are written into a staging folder and
    replace the folder's old ones only whole."""
    check_workers(workers)
    if episodes < 2:
        raise ArgumentError("episodes", episodes, "a scorecard needs at least 2 episodes (intervals)")
    if samples < 1:
        raise ArgumentError("samples", samples, "at least one sample a family")
    spec = PolicySpec.parse(policy)  # a bad policy is refused now, not after the baselines
    load_policy(spec, act=False)  # a run folder that is not one, likewise
    scenarios = load_scenarios(list(dict.fromkeys(families)) if families else None)  # a misspelled family too
    own = _name(policy)
    out = Path(out_dir) if out_dir else Path("runs") / f"scorecard_{Path(own).name or 'policy'}"
    cache, key = Path(baselines_dir), _baselines_key(episodes, samples, scenarios)
    baselines = [b for b in COMPARED if b != own]
    with exclusive_folder(out, "writing a scorecard"):
        staging = out / STAGING
        shutil.rmtree(staging, ignore_errors=True)  # a killed scorecard's
        try:
            _write_scorecard(policy, own, baselines, episodes, samples, families, cache, key, staging, progress,
                             workers)
            _replace_whole(staging, out)
        finally:
            shutil.rmtree(staging, ignore_errors=True)
    return out


STAGING = ".scorecard.partial"  # where a scorecard is written before it replaces the folder's old one
RESULTS = ("random", "scenarios", "random_traffic.csv", "families.csv", "samples.csv", "scorecard.png", "scorecard.md")


def _replace_whole(staging: Path, out: Path) -> None:
    """The staged results in place of the old ones (scorecard.md, the page, last)."""
    for name in RESULTS:
        old = out / name
        if old.is_dir():
            shutil.rmtree(old)
        else:
            old.unlink(missing_ok=True)
    for name in RESULTS:
        if (staging / name).exists():
            os.replace(staging / name, out / name)


def _write_scorecard(policy: str | Path, own: str, baselines: list[str], episodes: int, samples: int,
                     families: Sequence[str] | None, cache: Path, key: dict, out: Path, progress: bool,
                     workers: int) -> None:
    episode_table, steps = _random_traffic(policy, episodes, out / "random" / "policy", progress, workers)
    rows = [random_traffic_row(own, episode_table, steps)]
    if not _cached_baselines(cache, key):  # the baselines once, for every later scorecard of the same inputs
        with exclusive_folder(cache, "computing the scorecard's baselines"):
            (cache / "baselines.json").unlink(missing_ok=True)  # no key over half-replaced results
            for name in COMPARED:
                _random_traffic(name, episodes, cache / "random" / name, progress, workers)
            _, table = run_scenarios(list(COMPARED), families, samples, out_dir=cache / "scenarios",
                                     progress=progress, workers=workers)
            atomic_write_text(cache / "samples.csv", table.to_csv(index=False))
            atomic_write_text(cache / "baselines.json", json.dumps(key))
    for name in baselines:
        folder = cache / "random" / name
        rows.append(random_traffic_row(name, pd.read_csv(folder / "episodes.csv"),
                                       pd.read_csv(folder / "actions.csv")))
    random_table = pd.DataFrame(rows)
    baseline_samples = pd.read_csv(cache / "samples.csv")
    baseline_samples = baseline_samples[baseline_samples["policy"].isin(baselines)]
    _, mine = run_scenarios([policy], families, samples, out_dir=out / "scenarios", progress=progress,
                            workers=workers)
    if "fcd" in mine:  # a failed sample's FCD is named where it will lie once the staging folder is moved
        mine = mine.assign(fcd=mine["fcd"].fillna("").astype(str).str.replace(str(out), str(out.parent), regex=False))
    table = pd.concat([mine.assign(policy=own), baseline_samples], ignore_index=True)
    family_table = family_rows(table, [own] + baselines)
    atomic_write_text(out / "random_traffic.csv", random_table.to_csv(index=False))
    atomic_write_text(out / "families.csv", family_table.to_csv(index=False))
    atomic_write_text(out / "samples.csv", table.to_csv(index=False))
    atomic_write_bytes(out / "scorecard.png", frontier_picture(random_table, family_table, own))
    atomic_write_text(out / "scorecard.md", page(own, random_table, family_table, episodes, samples))


def family_rows(samples: pd.DataFrame, drivers: Sequence[str]) -> pd.DataFrame:
    rows = []
    for name in drivers:
        mine = samples[samples["policy"] == name]
        for scenario, group in [("all", mine), *mine.groupby("scenario", sort=True)]:
            passed, n = int(group["passed"].sum()), len(group)
            low, high = wilson_interval(passed, n)
            rows.append({"driver": name, "scenario": scenario, "samples": n, "passed": passed, "pass_rate": passed / n,
                         "pass_low": low, "pass_high": high, "failed_safety": int(group["failed_safety"].sum()),
                         "failed_progress": int(group["failed_progress"].sum()),
                         "failed_comfort": int(group["failed_comfort"].sum()),
                         "collisions": int(group["collision"].sum()),
                         "unavoidable_collisions": int((group["collision"] & ~group["avoidable"].astype(bool)).sum()),
                         "lane_changes_per_min": float(group["lane_changes_per_min"].mean())})
    return pd.DataFrame(rows)


def _interval(mean: float, low: float, high: float, digits: int = 0) -> str:
    return f"{mean:.{digits}f} [{low:.{digits}f}, {high:.{digits}f}]"


def _label(driver: str) -> str:
    return f"{driver} (the layer alone)" if driver in LAYER_ALONE else driver


def page(own: str, random_table: pd.DataFrame, family_table: pd.DataFrame, episodes: int, samples: int) -> str:
    lines = [f"# Scorecard: {own}", "",
             f"Random traffic: the paper scenario, {episodes} development test seeds from 1e9, the same for every "
             f"driver. Critical scenarios: {samples} development samples of every family, judged by the calibrated "
             "judge (docs/scenarios.md). 95 % intervals: t over episodes, Wilson for rates.", "",
             "![progress against safety](scorecard.png)", "", "## Random traffic", "",
             "| driver | progress in 100 s (m) | collisions | lane changes an episode | median time headway (s) "
             f"| time below {SHORT_HEADWAY_S:g} s headway |", "| --- | --- | --- | --- | --- | --- |"]
    for r in random_table.itertuples():
        lines.append(f"| {_label(r.driver)} | {_interval(r.progress_m, r.progress_low, r.progress_high)} | "
                     f"{r.collisions}/{r.episodes} [{r.collision_low:.3f}, {r.collision_high:.3f}] | "
                     f"{_interval(r.lane_changes, r.lane_changes_low, r.lane_changes_high, 1)} | "
                     f"{r.median_time_headway_s:.2f} | {r.short_headway_share:.1%} |")
    scenarios = [s for s in family_table["scenario"].unique() if s != "all"]
    lines += ["", "## Critical scenarios", "", "Samples passed of each family; the last columns count the samples "
              "that failed on safety, progress and comfort (one sample may fail on several), the collisions and, in "
              "brackets, those no driver that brakes in its lane avoids.", "",
              "| driver | " + " | ".join(scenarios) + " | all [Wilson] | safety | progress | comfort | collisions |",
              "| --- |" + " --- |" * (len(scenarios) + 5)]
    for driver, group in family_table.groupby("driver", sort=False):
        by = group.set_index("scenario")
        a = by.loc["all"]
        cells = [f"{int(by.loc[s, 'passed'])}/{int(by.loc[s, 'samples'])}" for s in scenarios]
        lines.append(f"| {_label(driver)} | " + " | ".join(cells)
                     + f" | {a.pass_rate:.2f} [{a.pass_low:.2f}, {a.pass_high:.2f}] "
                     f"| {int(a.failed_safety)} | {int(a.failed_progress)} | {int(a.failed_comfort)} | "
                     f"{int(a.collisions)} ({int(a.unavoidable_collisions)}) |")
    lines += ["", "## Against the baselines", ""]
    mine = random_table.set_index("driver").loc[own]
    mine_all = family_table[(family_table["driver"] == own) & (family_table["scenario"] == "all")].iloc[0]
    for other in [d for d in random_table["driver"] if d != own]:
        o = random_table.set_index("driver").loc[other]
        o_all = family_table[(family_table["driver"] == other) & (family_table["scenario"] == "all")].iloc[0]
        worse = [s for s in scenarios if _passed(family_table, own, s) < _passed(family_table, other, s)]
        lines.append(f"- **{_label(other)}**: progress {mine.progress_m - o.progress_m:+.0f} m; collisions "
                     f"{int(mine.collisions)} against {int(o.collisions)}; samples passed {int(mine_all.passed)} "
                     f"against {int(o_all.passed)}; "
                     + (f"passes fewer samples in {', '.join(worse)}" if worse else "at least as many in every family"))
    return "\n".join(lines) + "\n"


def _passed(table: pd.DataFrame, driver: str, scenario: str) -> int:
    return int(table[(table["driver"] == driver) & (table["scenario"] == scenario)]["passed"].iloc[0])


def frontier_picture(random_table: pd.DataFrame, family_table: pd.DataFrame, own: str) -> bytes:
    """Two panels: progress in random traffic against the scenario pass rate, and against the collision
    rate in random traffic; each driver a point with its intervals (PNG bytes)."""
    import io

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    overall = family_table[family_table["scenario"] == "all"].set_index("driver")
    fig, axes = plt.subplots(1, 2, figsize=(12, 5))
    colours = plt.get_cmap("tab10")
    for k, r in enumerate(random_table.itertuples()):
        f = overall.loc[r.driver]
        x, xerr = r.progress_m, [[r.progress_m - r.progress_low], [r.progress_high - r.progress_m]]
        mine = r.driver == own
        # each driver its own colour, and its name beside its point: with few episodes the intervals overlap
        style = dict(marker="*" if mine else "o", markersize=15 if mine else 7, capsize=3, color=colours(k % 10),
                     elinewidth=2.0 if mine else 1.0, alpha=1.0 if mine else 0.8, zorder=3 if mine else 2)
        label = f"{r.driver} (under test)" if mine else r.driver
        for ax, y, yerr in ((axes[0], f.pass_rate, [[f.pass_rate - f.pass_low], [f.pass_high - f.pass_rate]]),
                            (axes[1], r.collision_rate,
                             [[r.collision_rate - r.collision_low], [r.collision_high - r.collision_rate]])):
            ax.errorbar(x, y, xerr=xerr, yerr=yerr, label=label, **style)
            ax.annotate(r.driver, (x, y), textcoords="offset points", xytext=(6, 5 + 11 * k), fontsize=8,  # stacked
                        color=colours(k % 10), fontweight="bold" if mine else "normal")
    axes[0].set(xlabel="progress in random traffic (m in 100 s)", ylabel="critical samples passed (share)",
                title="progress against the critical scenarios", ylim=(-0.05, 1.05))
    axes[1].set(xlabel="progress in random traffic (m in 100 s)", ylabel="collision rate in random traffic",
                title="progress against collisions")
    for ax in axes:
        ax.legend(fontsize=8, loc="best")
        ax.grid(alpha=0.3)
    fig.suptitle(f"Scorecard of {own} (the star: the driver under test; bars: 95 % intervals); better is right "
                 "and up (left panel), right and down (right panel)", fontsize=10)
    fig.tight_layout()
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=110)
    plt.close(fig)
    return buffer.getvalue()
