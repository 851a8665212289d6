"""The critical-scenario headline table: trained runs (several training seeds a row) against the
reference model, in the paper scenario (held-out test seeds) and in every critical scenario.

    python scripts/results/critical_table.py --row "ddqn_critical=runs/ddqn_critical_seed0,runs/ddqn_critical_seed1" \\
        --episodes 50 --samples 20 --out docs/results/critical_scenarios/development

Development by default: the test seeds from 1e9 and the scenario samples from 0. ``--confirmatory``
uses the confirmatory seeds and samples instead, and records every evaluation in the ledger
(docs/results/confirmatory_ledger.csv): run it once, on a frozen configuration.

Writes OUT/paper.csv (per row: collisions with the Wilson interval; progress and return with the
hierarchical bootstrap over seeds and episodes, and a t-interval over the per-seed means),
OUT/families.csv (per row and scenario: the pass rate pooled over seeds with its Wilson interval,
the per-seed pass rates, the reference's, and whether the row passes at least as often) and
OUT/README.md (both as markdown). Every evaluation goes into RUN/evaluation_KIND and
RUN/scenarios_KIND, reused when there.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
import pandas as pd

from highway_sumo.analysis.tables import markdown
from highway_sumo.evaluation.evaluate import REFERENCE, evaluated_episodes
from highway_sumo.evaluation.scenarios import run_scenarios
from highway_sumo.evaluation.statistics import summarise, t_interval, wilson_interval
from highway_sumo.files import atomic_write_text



def paper_episodes(run: str, kind: str, episodes: int, confirmatory: bool, out: Path) -> pd.DataFrame:
    folder = out / "reference" / f"evaluation_{kind}" if run == REFERENCE else Path(run) / f"evaluation_{kind}"
    return evaluated_episodes(run, folder, episodes=episodes, confirmatory=confirmatory)


def scenario_samples(run: str, kind: str, samples: int, confirmatory: bool, out: Path) -> pd.DataFrame:
    folder = out / "reference" / f"scenarios_{kind}" if run == REFERENCE else Path(run) / f"scenarios_{kind}"
    if not (folder / "samples.csv").exists():
        run_scenarios([run], samples=samples, out_dir=folder, confirmatory=confirmatory)
    return pd.read_csv(folder / "samples.csv")


def interval(low: float, high: float) -> str:
    return f"[{low:.1f}, {high:.1f}]"


def paper_row(name: str, tables: list[pd.DataFrame]) -> dict:
    s = summarise(tables, ["distance", "normalised_return", "collision"]).set_index("metric")
    n = int(s.loc["collision", "n"])
    row = {"row": name, "seeds": len(tables), "episodes": n,
           "collisions": f"{int(round(s.loc['collision', 'mean'] * n))}/{n}",
           "collision rate [Wilson]": f"{s.loc['collision', 'mean']:.3f} "
                                      f"[{s.loc['collision', 'ci95_low']:.3f}, {s.loc['collision', 'ci95_high']:.3f}]"}
    for metric, label in (("distance", "progress (m)"), ("normalised_return", "normalised return")):
        seed_means = np.array([t[metric].mean() for t in tables])
        t_low, t_high = t_interval(seed_means) if len(tables) > 1 else (float("nan"), float("nan"))
        row[f"{label} [bootstrap]"] = f"{s.loc[metric, 'mean']:.1f} {interval(s.loc[metric, 'ci95_low'], s.loc[metric, 'ci95_high'])}"
        row[f"{label}, per-seed t"] = interval(t_low, t_high)
        row[f"{label}, per seed"] = ", ".join(f"{m:.1f}" for m in seed_means)
    return row


def family_rows(name: str, tables: list[pd.DataFrame], reference: pd.DataFrame) -> list[dict]:
    rows = []
    pooled = pd.concat(tables)
    for scenario, group in pooled.groupby("scenario", sort=True):
        passed, n = int(group["passed"].sum()), len(group)
        low, high = wilson_interval(passed, n)
        ref = reference[reference["scenario"] == scenario]
        ref_rate = float(ref["passed"].mean())
        per_seed = [float(t.loc[t["scenario"] == scenario, "passed"].mean()) for t in tables]
        rows.append({"row": name, "scenario": scenario, "samples": n, "passed": passed,
                     "pass rate [Wilson]": f"{passed / n:.2f} [{low:.2f}, {high:.2f}]",
                     "per seed": ", ".join(f"{r:.2f}" for r in per_seed),
                     "collisions": int(group["collision"].sum()),
                     "ego-fault collisions": int((group["fault"] == "ego").sum()),
                     # no driver that brakes in its lane avoids these (the competent driver collides too)
                     "unavoidable in lane": int((group["collision"] & ~group["avoidable"].astype(bool)).sum()),
                     "failed on safety": int(group["failed_safety"].sum()),
                     "failed on progress": int(group["failed_progress"].sum()),
                     "failed on comfort": int(group["failed_comfort"].sum()),
                     "reference": f"{ref_rate:.2f}", "at least the reference": passed / n >= ref_rate - 1e-12})
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--row", action="append", required=True, metavar="NAME=RUN[,RUN...]")
    parser.add_argument("--episodes", type=int, default=50, help="paper-scenario test episodes per run")
    parser.add_argument("--samples", type=int, default=20, help="samples per critical scenario")
    parser.add_argument("--confirmatory", action="store_true", help="the confirmatory seeds and samples (ledger)")
    parser.add_argument("--out", required=True)
    args = parser.parse_args()
    kind = "confirmatory" if args.confirmatory else "development"
    out = Path(args.out)
    ref_paper = paper_episodes(REFERENCE, kind, args.episodes, args.confirmatory, out)
    ref_scen = scenario_samples(REFERENCE, kind, args.samples, args.confirmatory, out)
    paper, families = [paper_row(REFERENCE, [ref_paper])], family_rows(REFERENCE, [ref_scen], ref_scen)
    for spec in args.row:
        name, _, runs = spec.partition("=")
        runs = [r for r in runs.split(",") if r]
        paper.append(paper_row(name, [paper_episodes(r, kind, args.episodes, args.confirmatory, out) for r in runs]))
        families += family_rows(name, [scenario_samples(r, kind, args.samples, args.confirmatory, out)
                                       for r in runs], ref_scen)
    paper, families = pd.DataFrame(paper), pd.DataFrame(families)
    atomic_write_text(out / "paper.csv", paper.to_csv(index=False))
    atomic_write_text(out / "families.csv", families.to_csv(index=False))
    text = (f"# Critical-scenario table ({kind})\n\n`python scripts/results/critical_table.py "
            + " ".join(f'--row "{r}"' for r in args.row)
            + f" --episodes {args.episodes} --samples {args.samples}{' --confirmatory' if args.confirmatory else ''}"
            f" --out {args.out}`\n\n## Paper scenario\n\n{markdown(paper)}\n\n"
            f"## Critical scenarios\n\n{markdown(families)}\n")
    atomic_write_text(out / "README.md", text)
    print(text)


if __name__ == "__main__":
    main()
