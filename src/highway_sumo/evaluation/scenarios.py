"""Drive policies through the critical scenarios and judge every sample (``highway-sumo scenarios``).

For each policy and scenario: ``samples`` concrete samples (env/scenarios.py), each one episode
with the safety measures on (sim/safety.py), judged on the scenario's criteria. The calibrated
competent driver of UN R157 drives every sample first: the progress it makes and what it asks of the
car behind are the sample's baseline (rollout/samples.py), and where it collides braking alone
could not avoid the collision, which the tables say instead of hiding it.

Writes into the output folder: ``families.csv`` (one row per policy and scenario: pass rate with
its Wilson interval, collisions, those the ego caused and those no competent driver avoids, the
worst minimum TTC and gap, the hardest braking of the ego, of the car it cut in front of and of the
car behind it, the worst rear TTC, the mean progress against the competent driver's, lane changes a
minute and the hardest jerk), ``samples.csv`` (one row per sample: parameters, measures, the
competent driver's, verdict and reasons) and, for every failed sample, its FCD in
``fcd/POLICY/LABEL.xml`` for ``highway-sumo replay``. With ``workers`` > 1 the samples are played in that
many processes (rollout/runner.py), with the same tables.
"""

from __future__ import annotations

import logging
import shutil
from dataclasses import replace
from functools import partial
from pathlib import Path
from typing import Sequence

import pandas as pd
from tqdm import tqdm

from highway_sumo.config.task import load_task, task_env
from highway_sumo.env.scenarios import LogicalScenario, load_scenarios, sample
from highway_sumo.errors import ArgumentError, ConfigError
from highway_sumo.evaluation.ledger import DEFAULT_LEDGER, record
from highway_sumo.evaluation.ledger import check as check_ledger
from highway_sumo.evaluation.policy import LoadedPolicy, PolicySpec, load_policy, policy_act
from highway_sumo.evaluation.statistics import wilson_interval
from highway_sumo.files import atomic_write_many, exclusive_folder
from highway_sumo.rollout import runner
from highway_sumo.rollout.pool import check_workers
from highway_sumo.rollout.samples import BASELINE_COLUMNS, baseline_of, judged, violations
from highway_sumo.seeds import CONFIRMATORY_SAMPLE_BASE

MAX_SAMPLES = 100_000
log = logging.getLogger(__name__)


# a column of families.csv -> the criterion that judges it; where a scenario sets that criterion null the
# column is reported only, and ``not_judged`` says so
JUDGED_BY = {"worst_min_ttc_s": "min_ttc_s", "worst_min_gap_m": "min_gap_m",
             "hardest_ego_braking_mps2": "max_ego_braking_mps2",
             "hardest_forced_braking_mps2": "max_forced_braking_mps2"}


def summarise_families(samples: pd.DataFrame, scenarios: Sequence[LogicalScenario] = ()) -> pd.DataFrame:
    """One row per policy and scenario from the per-sample table; with ``scenarios`` (the logical ones
    played), ``not_judged`` names the columns a scenario reports without judging them."""
    criteria = {s.name: s.criteria for s in scenarios}
    rows = []
    for (policy, scenario), group in samples.groupby(["policy", "scenario"], sort=False):
        passed, n = int(group["passed"].sum()), len(group)
        low, high = wilson_interval(passed, n)
        collided = group[group["collision"]]
        rows.append({
            "policy": policy, "scenario": scenario, "family": group["family"].iloc[0], "samples": n,
            "passed": passed, "pass_rate": passed / n, "pass_ci95_low": low, "pass_ci95_high": high,
            "failed_safety": int(group["failed_safety"].sum()), "failed_progress": int(group["failed_progress"].sum()),
            "failed_comfort": int(group["failed_comfort"].sum()),
            "collisions": len(collided), "ego_fault_collisions": int((collided["fault"] == "ego").sum()),
            "unavoidable_collisions": int((~collided["avoidable"]).sum()),
            "worst_min_ttc_s": float(group["min_ttc_s"].min()), "worst_min_gap_m": float(group["min_gap_m"].min()),
            "hardest_ego_braking_mps2": float(group["ego_max_braking_mps2"].max()),
            "hardest_forced_braking_mps2": float(group["forced_braking_mps2"].max()),
            "hardest_rear_braking_mps2": float(group["rear_braking_mps2"].max()),
            "worst_min_rear_ttc_s": float(group["min_rear_ttc_s"].min()),
            "mean_distance_m": float(group["distance"].mean()),
            "mean_progress_ratio": float(group["progress_ratio"].replace(float("inf"), float("nan")).mean()),
            "lane_changes_per_min": float(group["lane_changes_per_min"].mean()),
            "hardest_jerk_mps3": float(group["max_jerk_mps3"].max()),
            "not_judged": " ".join(column for column, key in JUDGED_BY.items()
                                   if getattr(criteria[scenario], key) is None) if scenario in criteria else "",
        })
    return pd.DataFrame(rows)


def _on_task(logical: list[LogicalScenario], task: str | Path) -> list[LogicalScenario]:
    """The families judged as ``task`` asks (its R157 bar), refused where its road is not the families' own."""
    loaded = load_task(task)
    network = task_env(loaded).road.network
    if network != "straight":
        raise ConfigError(f"--task {task}: its road is the network {network!r}, and the critical scenarios are "
                          "scripted on the straight three-lane road; judge a driver there with evaluate --task")
    bar = loaded.judge.max_short_gap_share
    return [s.model_copy(update={"criteria": s.criteria.model_copy(update={"max_short_gap_share": bar})})
            for s in logical]


def run_scenarios(policies: Sequence[str | Path | PolicySpec], scenarios: Sequence[str] | None = None,
                  samples: int = 20, out_dir: str | Path | None = "runs/scenarios", progress: bool = False,
                  first_sample: int = 0, confirmatory: bool = False,
                  ledger: str | Path = DEFAULT_LEDGER, workers: int = 1,
                  task: str | Path | None = None) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Every policy on samples ``first_sample`` ... ``first_sample + samples - 1`` of each scenario
    (default: every shipped one); with ``confirmatory``, counted from the confirmatory samples
    (seeds.py), each policy's run then recorded in ``ledger``. Returns the family table and the
    sample table; with ``out_dir`` also writes them there, and the FCD of each failed sample. ``workers``:
    processes that play the samples (the tables are the same with any number). On a benchmark ``task`` of the
    straight road (the families are scripted there), tuned_reference and frontier drive with the task's own
    parameters and every family is judged on the task's R157 following-distance bar besides its own criteria."""
    check_workers(workers)
    if not 1 <= samples <= MAX_SAMPLES:
        raise ArgumentError("samples", samples, f"must be between 1 and {MAX_SAMPLES}")
    if not 0 <= first_sample <= CONFIRMATORY_SAMPLE_BASE - samples:
        raise ArgumentError("first_sample", first_sample, f"must be from 0 to {CONFIRMATORY_SAMPLE_BASE - samples} "
                            "(higher indices are the confirmatory samples: confirmatory, --confirmatory)")
    if confirmatory:
        first_sample += CONFIRMATORY_SAMPLE_BASE
        ledger = check_ledger(ledger)  # a look that cannot be recorded is not taken
    if not policies:
        raise ConfigError("name at least one --policy")
    policies = list(dict.fromkeys(policies))  # a policy named twice is one run, one ledger row
    logical = load_scenarios(list(dict.fromkeys(scenarios)) if scenarios else None)
    if task is not None:
        logical = _on_task(logical, task)
    names = [s.name for s in logical]
    twice = sorted({n for n in names if names.count(n) > 1})
    if twice:
        raise ConfigError(f"two scenarios are named {', '.join(twice)} (a file of yours and a shipped one?): "
                          "give yours a name of its own (its name: key or its file name)")
    specs = {str(p): PolicySpec.parse(p) for p in policies}
    if task is not None:  # the fixed policies that have a task's own parameters take them
        specs = {name: replace(spec, task=str(task)) if spec.fixed else spec for name, spec in specs.items()}
    loaded = {name: load_policy(spec) for name, spec in specs.items()}
    for name, policy in loaded.items():
        if policy.env_config is not None and policy.env_config.road.network != "straight":
            raise ConfigError(f"--policy {name}: it was trained on the network {policy.env_config.road.network!r}, "
                              "and the critical scenarios are scripted on the straight three-lane road, not the "
                              "road it was trained for; judge it with highway-sumo evaluate on its network instead")
    if out_dir is None:
        families, table = _run(loaded, specs, logical, samples, first_sample, None, progress, workers)
        if confirmatory:
            _record(ledger, policies, families, first_sample, samples)
        return families, table
    out = Path(out_dir)
    if (out / "samples.csv").exists():
        log.warning("replacing the scenario tables (and failed samples' FCD) in %s", out)
    with exclusive_folder(out, "running scenarios"):
        shutil.rmtree(out / "fcd", ignore_errors=True)  # the FCD of an earlier run would not match its tables
        families, table = _run(loaded, specs, logical, samples, first_sample, out, progress, workers)
        if confirmatory:  # recorded first: a table is written only for a look the ledger holds
            try:
                _record(ledger, policies, families, first_sample, samples)
            except BaseException:
                shutil.rmtree(out / "fcd", ignore_errors=True)
                raise
        atomic_write_many({out / "samples.csv": table.to_csv(index=False).encode(),
                           out / "families.csv": families.to_csv(index=False).encode()})
    return families, table


def _record(ledger: Path, policies: Sequence, families: pd.DataFrame, first_sample: int, samples: int) -> None:
    for policy in policies:
        mine = families[families["policy"] == str(policy)]
        result = ", ".join(f"{r.scenario} {r.passed}/{r.samples}" for r in mine.itertuples())
        record(ledger, PolicySpec.parse(policy), f"scenarios ({len(mine)} scenarios)", first_sample,
               first_sample + samples - 1, int(mine["samples"].sum()), result)


def _run(loaded: dict[str, LoadedPolicy], specs: dict[str, PolicySpec], logical: list[LogicalScenario], samples: int,
         first_sample: int, out: Path | None, progress: bool, workers: int = 1) -> tuple[pd.DataFrame, pd.DataFrame]:
    concretes = [sample(s, first_sample + k) for s in logical for k in range(samples)]
    total = len(concretes) * (len(loaded) + 1)
    rows = []
    with tqdm(total=total, desc="scenarios", unit="ep", disable=not progress, dynamic_ncols=True) as bar:
        baselines = runner.competent_baselines(concretes, workers, bar)  # the competent driver first
        for name, policy in loaded.items():
            folder = None if out is None else out / "fcd" / _safe_name(name)
            played = runner.samples(partial(policy_act, specs[name]), concretes, policy.env_config,
                                    policy.env_overrides, baselines, folder, workers, bar, policy.act)
            rows += [{"policy": name, **row} for row in played]
    table = pd.DataFrame(rows)
    return summarise_families(table, logical), table


def rejudge(samples: pd.DataFrame, scenarios: Sequence[str | Path] | None = None) -> pd.DataFrame:
    """``samples`` (a ``samples.csv``) judged again from its measures on the criteria of ``scenarios`` (default:
    the shipped scenarios of its scenario names), without SUMO: a table written before a criterion
    changed, re-judged. The competent driver's measures come from the table's own ``competent_*`` columns."""
    needed = set(BASELINE_COLUMNS.values()) | {"scenario", "lane_changes", "rear_braking_mps2", "max_jerk_mps3"}
    missing = sorted(needed - set(samples.columns))
    if missing:
        raise ConfigError(f"this samples table cannot be re-judged: it lacks {', '.join(missing)} (a table from "
                          "before the calibrated judge: run the scenarios again)")
    logical = {s.name: s for s in load_scenarios(list(scenarios) if scenarios else sorted(samples["scenario"].unique()))}
    table = samples.copy()
    for column in ("fault", "collision_type", "collision_partner", "reasons", "failed_criteria"):
        if column in table:  # empty text reads back from CSV as NaN
            table[column] = table[column].astype(object).where(table[column].notna(), "")
    rows = []
    for row in table.to_dict("records"):
        rows.append({**row, **judged(violations(logical[row["scenario"]].criteria, row, baseline_of(row)))})
    return pd.DataFrame(rows, columns=samples.columns)


def _safe_name(policy: str) -> str:
    name = Path(policy).name or "policy"
    return "".join(ch if ch.isalnum() or ch in "-_." else "_" for ch in name)


def check_policy(policy: str | Path, scenarios: Sequence[str] | None = None, samples: int = 5,
                 min_pass_rate: float | None = None, not_worse_than: str | Path | None = None,
                 first_sample: int = 0) -> pd.DataFrame:
    """For a user's pytest suite: raise ``AssertionError`` where ``policy`` passes a scenario less often
    than ``min_pass_rate``, or less often than the policy ``not_worse_than`` (e.g. ``"reference"``) on
    the same samples. The message lists each failed sample and why. Returns the family table."""
    if min_pass_rate is None and not_worse_than is None:
        raise ConfigError("check_policy needs a bar: min_pass_rate, not_worse_than, or both")
    names = [policy] + ([not_worse_than] if not_worse_than is not None else [])
    families, table = run_scenarios(names, scenarios, samples, out_dir=None, first_sample=first_sample)
    mine = families[families["policy"] == str(policy)].set_index("scenario")
    problems = []
    for scenario, row in mine.iterrows():
        bar = min_pass_rate if min_pass_rate is not None else 0.0
        if not_worse_than is not None:
            other = families[(families["policy"] == str(not_worse_than)) & (families["scenario"] == scenario)]
            bar = max(bar, float(other["pass_rate"].iloc[0]))
        if row["pass_rate"] + 1e-12 < bar:
            failed = table[(table["policy"] == str(policy)) & (table["scenario"] == scenario) & ~table["passed"]]
            detail = "; ".join(f"sample {r.sample}: {r.reasons}" for r in failed.itertuples())
            problems.append(f"{scenario}: passed {row['passed']}/{row['samples']} (bar {bar:.2f}): {detail}")
    if problems:
        raise AssertionError(f"{policy} misses the bar in {len(problems)} scenario(s):\n" + "\n".join(problems))
    return families
