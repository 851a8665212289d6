"""How much the judge's verdicts depend on the competent driver's triggers (docs/scenarios.md).

The calibrated judge holds every sample against UN R157's careful and competent driver on the same sample.
Its numbers are R157's (0.75 s, 7.59 m/s2, 12.65 m/s3, 0.72 m), but three of its triggers are this
project's own: a closing-in hazard below a TTC of 4 s (JRC-FSM and esmini: 2 s), a reaction to every
perceived cut-in (esmini's ALKS reference driver: only under a TTC of 2 s), and its cruise model (a 2 s gap,
2 m/s2 braking). The drivers' own runs of the samples do not depend on the competent driver, so this
replays only the competent driver, once per variant, puts its measures in the samples' ``competent_*``
columns and judges them again (``evaluation.scenarios.rejudge``): per family and driver, the samples passed
under each variant.

    python scripts/results/competent_sensitivity.py \\
        --samples docs/results/driver/development_round4/baselines/samples.csv \\
        --out docs/results/critical_scenarios/competent_sensitivity
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import pandas as pd
from tqdm import tqdm

from highway_sumo.analysis.tables import markdown
from highway_sumo.env.scenarios import load_scenario, sample
from highway_sumo.errors import HighwaySumoError
from highway_sumo.evaluation.scenarios import rejudge
from highway_sumo.files import atomic_write_many, ensure_writable
from highway_sumo.rollout import runner
from highway_sumo.rollout.samples import BASELINE_COLUMNS

# each variant: its label and the competent_driver keys it changes (config/env.py, CompetentDriverConfig)
VARIANTS = {
    "shipped (TTC 4 s, every cut-in, 2 s / 2 m/s2 cruise)": {},
    "closing-in hazard below 2 s TTC (JRC, esmini)": {"hazard_ttc_s": 2.0},
    "cut-in a hazard only below 2 s TTC (esmini)": {"cut_in_reaction_ttc_s": 2.0},
    "both of the references' triggers": {"hazard_ttc_s": 2.0, "cut_in_reaction_ttc_s": 2.0},
    "cruise: 1.5 s gap, 3 m/s2 braking": {"cruise_time_headway_s": 1.5, "cruise_decel_mps2": 3.0},
}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--samples", required=True, help="a scenarios samples.csv (the drivers' judged samples)")
    parser.add_argument("--policy", action="append", default=None,
                        help="a driver of that table (repeatable; default: every one)")
    parser.add_argument("--out", required=True, help="write table.md and per_sample.csv here")
    parser.add_argument("--workers", type=int, default=1)
    args = parser.parse_args()
    try:
        run(args)
    except HighwaySumoError as err:
        sys.exit(f"competent_sensitivity.py: error: {err}")


def run(args: argparse.Namespace) -> None:
    out = ensure_writable(Path(args.out))
    table = pd.read_csv(args.samples)
    policies = args.policy or list(dict.fromkeys(table["policy"]))
    unknown = sorted(set(policies) - set(table["policy"]))
    if unknown:
        sys.exit(f"--policy {', '.join(unknown)}: not in {args.samples}")
    table = table[table["policy"].isin(policies)].reset_index(drop=True)
    keys = table[["scenario", "sample"]].drop_duplicates().itertuples(index=False)
    concretes = {(s, int(k)): sample(load_scenario(s), int(k)) for s, k in keys}
    rows = []
    for label, change in VARIANTS.items():
        with tqdm(total=len(concretes), desc=label[:30]) as bar:
            measured = runner.competent_baselines(list(concretes.values()), args.workers, bar, change)
        baselines = dict(zip(concretes, measured))
        variant = table.copy()
        for key, column in BASELINE_COLUMNS.items():
            variant[column] = [baselines[(s, int(k))][key] for s, k in zip(variant["scenario"], variant["sample"])]
        variant["avoidable"] = ~variant["competent_collision"].astype(bool)
        variant["progress_ratio"] = [d / c if c > 0 else float("inf")
                                     for d, c in zip(variant["distance"], variant["competent_distance"])]
        rows.append(rejudge(variant).assign(variant=label))
    judged = pd.concat(rows, ignore_index=True)
    counts = judged.groupby(["variant", "policy", "scenario"], sort=False)["passed"].sum().unstack("scenario")
    counts["all"] = counts.sum(axis=1)
    counts = counts.astype(int).reset_index()
    shipped = counts[counts["variant"] == next(iter(VARIANTS))].set_index("policy")["all"]
    counts["all, change"] = [int(a - shipped[p]) for p, a in zip(counts["policy"], counts["all"])]
    page = markdown(counts)
    print(page)
    kept = ["variant", "policy", "scenario", "sample", "passed", "reasons", "distance", *BASELINE_COLUMNS.values()]
    atomic_write_many({out / "per_sample.csv": judged[kept].to_csv(index=False).encode(),
                       out / "table.md": (page + "\n").encode()})


if __name__ == "__main__":
    main()
