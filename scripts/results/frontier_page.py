"""The frontier page of the paper scenario: every driver as a point of progress against safety, with its
intervals, in one picture and one table (docs/results/frontier/).

    python scripts/results/frontier_page.py --scorecard runs/frontier/models_best --scorecard runs/frontier/best_safe \\
        --label "runs/best_safe=models/best, safer lower level" \\
        --evaluated "ddqn_rss=runs/driver_dev/rss_nohw_seed0/evaluation,runs/driver_dev/scenarios/samples.csv,POLICY" \\
        --out docs/results/frontier
    python scripts/results/frontier_page.py --from-csv docs/results/frontier/frontier.csv --drop lookahead \\
        --evaluated "lookahead on the RSS layer=docs/results/frontier/lookahead_rss,..." --out docs/results/frontier

Reads each scorecard folder's random_traffic.csv and families.csv (``highway-sumo scorecard``: the
drivers of the calibrated judge, with the same cached baselines), a driver's own evaluation folder and
scenarios samples.csv (``--evaluated``: the same seeds and samples as the scorecards), and the committed critical-scenario
rows (docs/results/critical_scenarios/*/paper.csv: random traffic only, their scenario verdicts were the
first judge's). Writes OUT/frontier.png, OUT/frontier.csv and OUT/table.md.
"""

from __future__ import annotations

import argparse
import re
from pathlib import Path

import pandas as pd

from highway_sumo.evaluation.scorecard import family_rows, random_traffic_row
from highway_sumo.evaluation.statistics import wilson_interval
from highway_sumo.files import atomic_write_text

REPO = Path(__file__).resolve().parents[2]
CRITICAL_ROWS = REPO / "docs" / "results" / "critical_scenarios"
NUMBER = r"(-?[0-9.]+)"


def scorecard_rows(folder: Path, labels: dict[str, str]) -> list[dict]:
    random = pd.read_csv(folder / "random_traffic.csv")
    families = pd.read_csv(folder / "families.csv")
    overall = families[families["scenario"] == "all"].set_index("driver")
    rows = []
    for r in random.itertuples():
        f = overall.loc[r.driver]
        rows.append({"driver": labels.get(r.driver, r.driver), "judge": "calibrated", "seeds": 1,
                     "progress_m": r.progress_m, "progress_low": r.progress_low, "progress_high": r.progress_high,
                     "collisions": int(r.collisions), "episodes": int(r.episodes), "collision_rate": r.collision_rate,
                     "collision_low": r.collision_low, "collision_high": r.collision_high,
                     "lane_changes": r.lane_changes, "samples_passed": int(f.passed), "samples": int(f.samples),
                     "pass_rate": f.pass_rate, "pass_low": f.pass_low, "pass_high": f.pass_high})
    return rows


def evaluated_row(label: str, spec: str) -> dict:
    """``EVAL_DIR,SAMPLES_CSV,POLICY``: an evaluate folder and a scenarios samples.csv, POLICY's rows of it."""
    try:
        eval_dir, samples_csv, policy = spec.split(",")
    except ValueError:
        raise SystemExit(f"--evaluated {label}={spec}: expected EVAL_DIR,SAMPLES_CSV,POLICY") from None
    actions = Path(eval_dir) / "actions.csv"  # not committed for every row: then no headway measure
    steps = pd.read_csv(actions) if actions.exists() else pd.DataFrame({"time_headway_s": []})
    r = random_traffic_row(label, pd.read_csv(Path(eval_dir) / "episodes.csv"), steps)
    samples = pd.read_csv(samples_csv)
    if policy not in set(samples["policy"]):
        raise SystemExit(f"--evaluated {label}: {samples_csv} has no samples of the policy {policy}")
    f = family_rows(samples, [policy]).set_index("scenario").loc["all"]
    return {"driver": label, "judge": "calibrated", "seeds": 1, "progress_m": r["progress_m"],
            "progress_low": r["progress_low"], "progress_high": r["progress_high"], "collisions": r["collisions"],
            "episodes": r["episodes"], "collision_rate": r["collision_rate"], "collision_low": r["collision_low"],
            "collision_high": r["collision_high"], "lane_changes": r["lane_changes"],
            "samples_passed": int(f.passed), "samples": int(f.samples), "pass_rate": f.pass_rate,
            "pass_low": f.pass_low, "pass_high": f.pass_high}


def committed_rows() -> list[dict]:
    """The learned rows of the critical-scenario rounds, in random traffic (their run folders are gone)."""
    rows, seen = [], set()
    for path in sorted(CRITICAL_ROWS.glob("*/paper.csv")):
        for r in pd.read_csv(path).itertuples(index=False):
            name = r.row
            if name in ("reference", "ddqn_best") or name in seen:
                continue  # the reference and models/best are on the scorecards, judged anew
            seen.add(name)
            mean, low, high = map(float, re.match(rf"{NUMBER} \[{NUMBER}, {NUMBER}\]", r[5]).groups())
            k, n = map(int, r.collisions.split("/"))
            c_low, c_high = wilson_interval(k, n)
            rows.append({"driver": name, "judge": f"first ({path.parent.name})", "seeds": int(r.seeds),
                         "progress_m": mean, "progress_low": low, "progress_high": high, "collisions": k,
                         "episodes": n, "collision_rate": k / n, "collision_low": c_low, "collision_high": c_high,
                         "lane_changes": float("nan"), "samples_passed": None, "samples": None,
                         "pass_rate": float("nan"), "pass_low": float("nan"), "pass_high": float("nan")})
    return rows


def picture(table: pd.DataFrame, path: Path) -> Path:
    from highway_sumo.analysis.episode_figures import plt, save_figure  # the Agg backend, and a whole file

    fig, axes = plt.subplots(1, 2, figsize=(13, 5.2))
    cmap = plt.get_cmap("tab20")
    for k, r in enumerate(table.itertuples()):
        colour = cmap(k % 20)
        xerr = [[r.progress_m - r.progress_low], [r.progress_high - r.progress_m]]
        hollow = r.judge != "calibrated"
        style = dict(marker="s" if hollow else "o", markersize=7, capsize=3, color=colour,
                     markerfacecolor="none" if hollow else colour)
        if not hollow:
            axes[0].errorbar(r.progress_m, r.pass_rate, xerr=xerr, label=r.driver,
                             yerr=[[r.pass_rate - r.pass_low], [r.pass_high - r.pass_rate]], **style)
        axes[1].errorbar(r.progress_m, r.collision_rate, xerr=xerr, label=r.driver,
                         yerr=[[r.collision_rate - r.collision_low], [r.collision_high - r.collision_rate]], **style)
    axes[0].set(xlabel="progress in 100 s of random traffic (m)", ylabel="critical samples passed (share)",
                title="progress against the critical scenarios (calibrated judge)", ylim=(-0.05, 1.05))
    axes[1].set(xlabel="progress in 100 s of random traffic (m)", ylabel="collision rate in random traffic",
                title="progress against collisions (hollow: rows of the first judge)")
    axes[1].legend(fontsize=7, loc="upper left", ncol=1)
    for ax in axes:
        ax.grid(alpha=0.3)
    fig.suptitle("The paper scenario's frontier: right is faster; up (left) and down (right) is safer; 95 % intervals",
                 fontsize=10)
    fig.tight_layout()
    return save_figure(fig, path)


def markdown(table: pd.DataFrame) -> str:
    lines = ["| driver | judge | seeds | progress (m) [95 %] | collisions | lane changes an episode | critical samples "
             "passed [Wilson] |", "| --- | --- | --- | --- | --- | --- | --- |"]
    for r in table.itertuples():
        passed = "-" if r.samples is None or pd.isna(r.samples) else \
            f"{int(r.samples_passed)}/{int(r.samples)} [{r.pass_low:.2f}, {r.pass_high:.2f}]"
        changes = "-" if pd.isna(r.lane_changes) else f"{r.lane_changes:.1f}"
        lines.append(f"| {r.driver} | {r.judge} | {r.seeds} | {r.progress_m:.0f} [{r.progress_low:.0f}, "
                     f"{r.progress_high:.0f}] | {r.collisions}/{r.episodes} | {changes} | {passed} |")
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scorecard", action="append", default=[], help="a scorecard folder (repeatable)")
    parser.add_argument("--from-csv", default=None, metavar="FRONTIER_CSV",
                        help="start from an earlier page's frontier.csv (its scorecard folders need not exist)")
    parser.add_argument("--drop", action="append", default=[], metavar="DRIVER",
                        help="with --from-csv: leave out this row (repeatable), e.g. one measured again")
    parser.add_argument("--evaluated", action="append", default=[], metavar="LABEL=EVAL_DIR,SAMPLES_CSV,POLICY",
                        help="a driver's evaluation folder and its scenario samples (repeatable)")
    parser.add_argument("--label", action="append", default=[], metavar="DRIVER=LABEL",
                        help="a driver's name on the page (repeatable)")
    parser.add_argument("--out", required=True)
    args = parser.parse_args()
    labels = dict(item.split("=", 1) for item in args.label)
    if not args.scorecard and not args.from_csv:
        parser.error("name a --scorecard folder or an earlier --from-csv")
    rows, seen = [], set()
    if args.from_csv:
        earlier = pd.read_csv(args.from_csv)
        unknown = sorted(set(args.drop) - set(earlier["driver"]))
        if unknown:
            parser.error(f"--drop {', '.join(unknown)}: no such row in {args.from_csv}")
        earlier = earlier[~earlier["driver"].isin(args.drop) & (earlier["judge"] == "calibrated")]
        rows += earlier.to_dict("records")  # its first-judge rows come again from committed_rows()
        seen |= set(earlier["driver"])
    for folder in args.scorecard:
        for row in scorecard_rows(Path(folder), labels):
            if row["driver"] not in seen:  # the baselines appear on every scorecard, the same
                seen.add(row["driver"])
                rows.append(row)
    for item in args.evaluated:
        label, spec = item.split("=", 1)
        rows.append(evaluated_row(label, spec))
    table = pd.DataFrame(rows + committed_rows())
    out = Path(args.out)
    atomic_write_text(out / "frontier.csv", table.to_csv(index=False))
    atomic_write_text(out / "table.md", markdown(table) + "\n")
    picture(table, out / "frontier.png")
    print(markdown(table))


if __name__ == "__main__":
    main()
