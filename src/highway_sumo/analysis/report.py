"""Table I and ``report.md`` of a finished study, with its figures (study_figures.py) and the
paper's claims checked against its numbers (claims.py). Reads only the files the study wrote."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd

from highway_sumo.analysis.claims import (
    PAPER_STOPS_COLLIDING, PAPER_TABLE_I, no_more_collisions, stops_per_method, verdict,
)
from highway_sumo.analysis.study_figures import (
    SCENARIO_TITLES, curve_figure, fig7, fig8, fig10, fig11, replay_figures,
)
from highway_sumo.evaluation.evaluate import TEST_SETS, SUMMARY_METRICS
from highway_sumo.evaluation.statistics import SAFE_SPEED, short_number, summarise
from highway_sumo.files import atomic_write_text
from highway_sumo.machine import machine_description


def _curves(plan) -> dict[str, list[pd.DataFrame]]:
    """Per method, one per-episode table per seed (the reference on the same training seeds)."""
    curves = {"reference": [pd.read_csv(plan.out / "reference" / f"curve_seed{s}.csv") for s in plan.seeds]}
    for m in plan.methods:
        curves[m] = [pd.read_csv(plan.run_dir(m, s) / "metrics.csv") for s in plan.seeds]
    return curves


def _test_tables(plan) -> pd.DataFrame:
    """Per scenario and method: pooled means with the intervals of evaluation/statistics.py and the
    per-seed means (the reference drives once, on the same test seeds)."""
    rows = []
    for scenario in TEST_SETS:
        folders = {"reference": [plan.eval_dir("reference", None, scenario)]}
        folders.update({m: [plan.eval_dir(m, s, scenario) for s in plan.seeds] for m in plan.methods})
        for method, dirs in folders.items():
            per_seed = [pd.read_csv(d / "episodes.csv") for d in dirs]
            for r in summarise(per_seed, SUMMARY_METRICS).to_dict("records"):
                rows.append({"scenario": scenario, "method": method, **r})
    return pd.DataFrame(rows)


def _table_i(plan) -> pd.DataFrame:
    rows = []
    for method in plan.methods:
        summaries = [json.loads((plan.run_dir(method, s) / "train_summary.json").read_text()) for s in plan.seeds]
        train_s = [t["training_wall_time_s"] for t in summaries]
        selection_s = [t.get("validation_time_s", 0.0) for t in summaries]  # training.validation, if on
        test = [json.loads((plan.eval_dir(method, s, "paper") / "evaluation.json").read_text()) for s in plan.seeds]
        per_episode = float(np.mean([t["test_time_per_episode_s"] for t in test]))
        paper_h, paper_test = PAPER_TABLE_I.get(method, (float("nan"), float("nan")))
        rows.append({"method": method, "training_time_s": float(np.mean(train_s)),
                     "training_time_h": float(np.mean(train_s)) / 3600, "paper_training_time_h": paper_h,
                     "model_selection_time_s": float(np.mean(selection_s)),
                     "test_time_10_episodes_s": 10 * per_episode, "paper_testing_time_s": paper_test,
                     "test_episodes_timed": int(np.mean([t["episodes"] for t in test]))})
    return pd.DataFrame(rows)


def _fmt(row) -> str:
    if np.isnan(row["mean"]):
        return "- (no episode)"
    if np.isnan(row["ci95_low"]):  # one episode: no interval to give
        return f"{short_number(row['mean'])} (one episode: no interval)"
    return f"{short_number(row['mean'])} [{short_number(row['ci95_low'])}, {short_number(row['ci95_high'])}]"


def _fmt_rate(row) -> str:
    return f"{row['mean']:.3g} [{row['ci95_low']:.3g}, {row['ci95_high']:.3g}] ({round(row['mean'] * row['n'])}/{row['n']})"


def write_figures_and_report(plan) -> Path:
    figures = plan.out / "figures"
    figures.mkdir(parents=True, exist_ok=True)
    curves = _curves(plan)
    stops = stops_per_method(curves)
    curve_figure(curves, figures / "fig5_normalised_reward.png", [("normalised_return", "normalised return")],
                 "normalised average reward per training episode")
    curve_figure(curves, figures / "fig6_speed_distance.png",
                 [("mean_speed", "mean speed (m/s)"), ("distance", "distance travelled (m)")],
                 "ego speed and travelled distance per training episode")
    fig7(curves, stops, figures / "fig7_collisions.png")
    fig8(plan, figures / "fig8_actions.png")
    curve_figure(curves, figures / "fig9_td_error.png", [("mean_abs_td_error", "mean |TD error|")],
                 "mean Q discrepancy (|TD error|) during training", methods=list(plan.methods))
    fig10(plan, figures / "fig10_accumulated_reward.png")
    results = _test_tables(plan)
    atomic_write_text(plan.out / "test_results.csv", results.to_csv(index=False))
    fig11(results, figures / "fig11_test_reward.png")
    replays = replay_figures(plan, figures)
    table_i = _table_i(plan)
    atomic_write_text(plan.out / "table1.csv", table_i.to_csv(index=False))
    report = _report_text(plan, results, table_i, stops, curves, replays)
    atomic_write_text(plan.out / "report.md", report)
    return plan.out / "report.md"


def _report_text(plan, results, table_i, stops, curves, replays) -> str:
    get = lambda sc, m, metric: results[(results.scenario == sc) & (results.method == m) &  # noqa: E731
                                        (results.metric == metric)].iloc[0].to_dict()
    methods = ["reference", *plan.methods]
    n_test = plan.test_episodes * len(plan.seeds)
    episode_s = plan.env.simulation.episode_s
    lines = [
        f"# {plan.experiment.name}: the study of Liao et al. on SUMO{' (quick run)' if plan.quick else ''}",
        "",
        *([f"A quick run ({plan.episodes} training episodes of {episode_s:g} s, {plan.test_episodes} test seeds): "
           "it shows the pipeline works, not what the paper claims; no claim is judged.", ""] if plan.quick else []),
        f"Machine: {machine_description()}. Methods: {', '.join(methods)}; training seeds {list(plan.seeds)}, "
        f"{plan.episodes} training episodes each; {plan.test_episodes} held-out test seeds (>= 1e9), the same for "
        "every method and for the reference model, which drives them once.",
        "",
        "How to read the numbers: each cell is the mean over all test episodes of all training seeds, with a 95% "
        "interval. Collision rates have Wilson score intervals (with the count); every other metric has a "
        "hierarchical bootstrap interval (training seeds resampled, then the episodes of each), so the spread "
        "between seeds counts, not only that between episodes. Progress is the distance driven in the episode: a "
        "crashed ego makes no more progress, whereas its mean speed keeps the speed of its first seconds, so speed "
        "is compared on collision-free episodes only. The last column gives the mean progress of each training seed.",
        "",
    ]
    for sc in TEST_SETS:
        lines += [f"## Test results: {SCENARIO_TITLES[sc]}", "",
                  f"| method | progress in {episode_s:g} s (m) | collision rate | normalised return | speed, collision-free "
                  "episodes (m/s) | mean speed, all episodes (m/s) | progress per seed (m) |",
                  "| --- | --- | --- | --- | --- | --- | --- |"]
        for m in methods:
            d = get(sc, m, "distance")
            cells = [_fmt(d), _fmt_rate(get(sc, m, "collision")), _fmt(get(sc, m, "normalised_return")),
                     _fmt(get(sc, m, SAFE_SPEED)), _fmt(get(sc, m, "mean_speed")),
                     "-" if m == "reference" else ", ".join(f"{float(x):.0f}" for x in str(d["per_seed"]).split(";"))]
            lines.append(f"| {m} | " + " | ".join(cells) + " |")
        lines.append("")
    timed = int(table_i["test_episodes_timed"].min()) if len(table_i) else 0
    scaled = "" if timed == 10 else f", scaled from the {timed} timed"
    lines += ["## Table I", "", f"| method | training (ours) | training (paper) | test, 10 episodes (ours{scaled}) | "
              "testing (paper) |", "| --- | --- | --- | --- | --- |"]
    def paper(value: float, unit: str) -> str:
        return "-" if np.isnan(value) else f"{value:g} {unit}"  # the paper has no such method

    for r in table_i.to_dict("records"):
        selection = f" + {r['model_selection_time_s']:.0f} s model selection" if r["model_selection_time_s"] else ""
        lines.append(f"| {r['method']} | {r['training_time_s']:.0f} s ({r['training_time_h']:.3f} h){selection} | "
                     f"{paper(r['paper_training_time_h'], 'h')} | {r['test_time_10_episodes_s']:.2f} s | "
                     f"{paper(r['paper_testing_time_s'], 's')} |")
    lines += ["", "## The paper's claims, against these numbers", ""]
    claims = []
    if "ddqn" in plan.methods and "dqn" in plan.methods:
        final = {m: [t["normalised_return"].tail(min(100, len(t))).mean() for t in curves[m]] for m in ("dqn", "ddqn")}
        claims.append(("DDQN ends training with a higher reward than DQN (Fig. 5)",
                       f"mean normalised return of the last 100 training episodes, per seed: DQN "
                       f"{np.round(final['dqn'], 1).tolist()}, DDQN {np.round(final['ddqn'], 1).tolist()}",
                       "not shown (one seed)" if len(plan.seeds) < 2 else
                       "agrees" if min(final["ddqn"]) > max(final["dqn"]) else
                       ("does not agree (the opposite holds)" if max(final["ddqn"]) < min(final["dqn"]) else
                        "not shown (the seeds overlap)")))
    for m in plan.methods:
        for metric, claim in (("normalised_return", "earns a higher test reward than the reference model (Fig. 5, 11)"),
                              ("distance", f"makes more progress in {episode_s:g} s than the reference model"),
                              (SAFE_SPEED, "drives faster than the reference model (collision-free episodes)")):
            a, b = get("paper", m, metric), get("paper", "reference", metric)
            claims.append((f"{m} {claim}", f"{m} {_fmt(a)} vs reference {_fmt(b)}", verdict(a, b)))
        a, b = get("paper", m, "collision"), get("paper", "reference", "collision")
        claims.append((f"{m} collides no more than the reference model on test seeds",
                       f"{m} {_fmt_rate(a)} vs reference {_fmt_rate(b)}", no_more_collisions(a, b)))
    for m, paper_episode in PAPER_STOPS_COLLIDING.items():
        if m in stops:
            ours = ["never" if s is None else s for s in stops[m]]
            claims.append((f"{m} stops colliding after about {paper_episode} training episodes (Fig. 7)",
                           f"episode after which no training episode collides, per seed: {ours}",
                           "agrees" if all(isinstance(s, int) and s <= paper_episode for s in ours)
                           else "does not agree"))
    for r in table_i.to_dict("records"):
        if r["method"] in PAPER_TABLE_I:
            claims.append((f"{r['method']} trains in {r['paper_training_time_h']:g} h (Table I)",
                           f"{r['training_time_s']:.0f} s here", "ours is faster" if
                           r["training_time_h"] < r["paper_training_time_h"] else "ours is slower"))
    for m in plan.methods:
        a, b = get("adaptability", m, "normalised_return"), get("adaptability", "reference", "normalised_return")
        claims.append((f"beyond the paper: {m} earns more than the reference model in denser, slower traffic",
                       f"{m} {_fmt(a)} vs reference {_fmt(b)}; collision rate "
                       f"{_fmt_rate(get('adaptability', m, 'collision'))}", verdict(a, b)))
    if plan.quick:  # 20 short episodes can neither confirm nor refute a claim about 2000 long ones
        claims = [(c, w, "not judged (quick run)") for c, w, _ in claims]
    lines += ["| claim | what we measured | verdict |", "| --- | --- | --- |"]
    lines += [f"| {c} | {w} | {v} |" for c, w, v in claims]
    beyond = [m for m in plan.methods if m not in PAPER_TABLE_I]
    if beyond:
        lines += ["", f"## The bars for a learned driver that wins (paper scenario, {n_test} test episodes per method)",
                  "", "| method | at most 1 collision | progress above the reference, intervals apart | "
                  "normalised return above the reference, intervals apart |", "| --- | --- | --- | --- |"]
        for m in beyond:
            c = get("paper", m, "collision")
            hits = round(c["mean"] * c["n"])
            cells = [f"{'met' if hits <= 1 else 'missed'} ({hits}/{c['n']})"]
            for metric in ("distance", "normalised_return"):
                a, b = get("paper", m, metric), get("paper", "reference", metric)
                cells.append(f"{'met' if verdict(a, b) == 'agrees' else 'missed'} ({_fmt(a)} vs {_fmt(b)})")
            lines.append(f"| {m} | " + " | ".join(cells) + " |")
    lines += ["", "## Figures", ""]
    for name in sorted(p.name for p in (plan.out / "figures").glob("*.png")):
        lines.append(f"- `figures/{name}`")
    if "car_following" not in replays:
        lines.append(f"- Fig. 12: no collision-free test episode of training seed {plan.seeds[0]} or of the "
                     "reference to show")
    if "collision" not in replays:
        lines.append(f"- Fig. 13: no test episode of training seed {plan.seeds[0]} (the seed the figures show) "
                     "or of the reference ended in a collision")
    lines += ["", "No claim here goes beyond these tables; `test_results.csv` and `table1.csv` hold every number.", ""]
    return "\n".join(lines)
