"""Figures (the paper's Fig. 5-13), Table I and ``report.md`` of a finished study.

Reads only the files the study wrote; bands are the min-max range over seeds of a per-episode
rolling mean (``ROLLING`` episodes), lines their mean.
"""

from __future__ import annotations

import json
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from highway_sumo.analysis.replay import replay  # noqa: E402
from highway_sumo.env.actions import MetaAction  # noqa: E402
from highway_sumo.env.reward import Reward  # noqa: E402
from highway_sumo.evaluation.evaluate import SCENARIOS, SUMMARY_METRICS  # noqa: E402
from highway_sumo.evaluation.statistics import SAFE_SPEED, short_number, summarise  # noqa: E402
from highway_sumo.files import atomic_write_text, atomic_write_with  # noqa: E402
from highway_sumo.machine import machine_description  # noqa: E402

ROLLING = 50
SCENARIO_TITLES = {"paper": "paper scenario, held-out seeds (section IV.C)",
                   "adaptability": "denser, slower traffic (beyond the paper)"}
PAPER_TABLE_I = {"dqn": (8.0, 27.89), "ddqn": (6.0, 26.56)}  # training h, testing s
PAPER_STOPS_COLLIDING = {"reference": 1950, "dqn": 1700, "ddqn": 1300}
COLOURS = {"reference": "tab:gray", "dqn": "tab:blue", "ddqn": "tab:red"}


def _colour(method: str) -> str:
    return COLOURS.get(method, "tab:green")


def _curves(plan) -> dict[str, list[pd.DataFrame]]:
    """Per method, one per-episode table per seed (the reference on the same training seeds)."""
    curves = {"reference": [pd.read_csv(plan.out / "reference" / f"curve_seed{s}.csv") for s in plan.seeds]}
    for m in plan.methods:
        curves[m] = [pd.read_csv(plan.run_dir(m, s) / "metrics.csv") for s in plan.seeds]
    return curves


def _band(ax, tables: list[pd.DataFrame], column: str, label: str, colour: str) -> None:
    if label == "reference":  # it does not learn: its level over the episodes it drove, and their spread
        values = np.concatenate([t[column].astype(float).to_numpy() for t in tables])
        ax.axhline(np.mean(values), color=colour, ls="-.", label=f"reference (mean of {len(values)} episodes)")
        return
    n = min(len(t) for t in tables)
    window = max(1, min(ROLLING, n // 5 or 1))
    series = []
    for t in tables:
        x = t[column].astype(float).iloc[:n].reset_index(drop=True)
        series.append(x.rolling(window, min_periods=1).mean())
    data = np.vstack([s.to_numpy() for s in series])
    episodes = np.arange(1, n + 1)
    ax.plot(episodes, data.mean(axis=0), color=colour, label=label)
    if len(tables) > 1:
        ax.fill_between(episodes, data.min(axis=0), data.max(axis=0), color=colour, alpha=0.2)


def stops_colliding(table: pd.DataFrame) -> int | None:
    """The episode after which no training episode collides any more (None: the last one collided)."""
    hits = np.flatnonzero(table["collision"].astype(bool).to_numpy())
    if len(hits) == 0:
        return 0
    last = int(hits[-1]) + 1
    return None if last == len(table) else last


def _curve_figure(plan, curves, path: Path, panels: list[tuple[str, str]], title: str,
                  methods: list[str] | None = None) -> Path:
    fig, axes = plt.subplots(len(panels), 1, figsize=(9, 3.4 * len(panels)), sharex=True, squeeze=False)
    for ax, (column, ylabel) in zip(axes[:, 0], panels):
        for method in methods or curves:
            _band(ax, curves[method], column, method, _colour(method))
        ax.set_ylabel(ylabel)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    axes[-1, 0].set_xlabel("training episode")
    axes[0, 0].set_title(title + f" (rolling mean over {ROLLING} episodes; band: min-max over seeds)", fontsize=9)
    fig.tight_layout()
    atomic_write_with(path, lambda f: fig.savefig(f, format=path.suffix[1:], dpi=110))
    plt.close(fig)
    return path


def _fig7(plan, curves, path: Path) -> tuple[Path, dict]:
    fig, ax = plt.subplots(figsize=(9, 3.6))
    stops = {}
    for method, tables in curves.items():
        _band(ax, tables, "collision", method, _colour(method))
        stops[method] = [stops_colliding(t) for t in tables]
        known = [s for s in stops[method] if s is not None]
        if len(known) == len(tables):
            ax.axvline(np.mean(known), color=_colour(method), ls="--", lw=1)
    ax.set_ylabel("collision rate")
    ax.set_xlabel("training episode")
    ax.set_title("collisions per episode (dashed: the episode after which a method stops colliding)", fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    atomic_write_with(path, lambda f: fig.savefig(f, format=path.suffix[1:], dpi=110))
    plt.close(fig)
    return path, stops


def _test_tables(plan) -> pd.DataFrame:
    """Per scenario and method: pooled means with the intervals of evaluation/statistics.py and the
    per-seed means (the reference drives once, on the same test seeds)."""
    rows = []
    for scenario in SCENARIOS:
        folders = {"reference": [plan.eval_dir("reference", None, scenario)]}
        folders.update({m: [plan.eval_dir(m, s, scenario) for s in plan.seeds] for m in plan.methods})
        for method, dirs in folders.items():
            per_seed = [pd.read_csv(d / "episodes.csv") for d in dirs]
            for r in summarise(per_seed, SUMMARY_METRICS).to_dict("records"):
                rows.append({"scenario": scenario, "method": method, **r})
    return pd.DataFrame(rows)


def _fig8(plan, path: Path) -> Path:
    methods = ["reference", *plan.methods]
    fig, axes = plt.subplots(len(methods), 1, figsize=(9, 1.8 * len(methods)), sharex=True, squeeze=False)
    for ax, method in zip(axes[:, 0], methods):
        folder = plan.eval_dir(method, plan.seeds[0], "paper")
        episodes = pd.read_csv(folder / "episodes.csv")
        safe = episodes[~episodes["collision"]]
        chosen = (safe if len(safe) else episodes).sort_values("steps", ascending=False).iloc[0]
        actions = pd.read_csv(folder / "actions.csv")
        a = actions[actions["seed"] == chosen["seed"]]
        ax.step(a["step"], a["action"] + 1, where="post", color=_colour(method))
        ax.set_yticks(range(1, 6), [m.name for m in MetaAction], fontsize=7)
        status = "successful" if not chosen["collision"] else "longest (no successful one)"
        ax.set_title(f"{method}: {status} test episode, seed {int(chosen['seed'])}", fontsize=9)
        ax.grid(alpha=0.3)
    axes[-1, 0].set_xlabel("policy step (s)")
    fig.tight_layout()
    atomic_write_with(path, lambda f: fig.savefig(f, format=path.suffix[1:], dpi=110))
    plt.close(fig)
    return path


def _featured_fcds(plan) -> dict[str, tuple[Path, int]]:
    """The FCD file and test seed of episodes A (Fig. 12, long car following) and B (Fig. 13, a
    collision), where the study recorded them (``fcd/{label}/fcd_{seed}.xml``)."""
    featured = {}
    for label in ("car_following", "collision"):
        fcds = sorted((plan.out / "fcd" / label).glob("fcd_*.xml"))
        if fcds:
            featured[label] = (fcds[0], int(fcds[0].stem.split("_")[-1]))
    return featured


def _fig10(plan, path: Path) -> Path:
    """The paper's Fig. 10 as its text reads it: the reward accumulated step by step within the two
    test episodes A and B it discusses, for every method (training seed ``plan.seeds[0]``)."""
    reward = Reward(plan.env)
    featured = _featured_fcds(plan)
    fig, axes = plt.subplots(1, max(1, len(featured)), figsize=(11, 3.8), squeeze=False)
    for ax, (label, (_, test_seed)) in zip(axes[0], featured.items()):
        for method in ["reference", *plan.methods]:
            seed = None if method == "reference" else plan.seeds[0]
            actions = pd.read_csv(plan.eval_dir(method, seed, "paper") / "actions.csv")
            steps = actions[actions["seed"] == test_seed]
            per_step = [reward.normalised(reward.terms(bool(c), v, int(lane)))
                        for c, v, lane in zip(steps["collision"], steps["speed"], steps["lane"])]
            name = method if seed is None else f"{method} (seed {seed})"
            ax.plot(steps["step"], np.cumsum(per_step), color=_colour(method), label=name)
        letter = "A" if label == "car_following" else "B"
        ax.set_title(f"episode {letter} (test seed {test_seed}: Fig. {12 if letter == 'A' else 13})", fontsize=9)
        ax.set_xlabel("policy step (s)")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    axes[0, 0].set_ylabel("accumulated normalised reward")
    fig.tight_layout()
    atomic_write_with(path, lambda f: fig.savefig(f, format=path.suffix[1:], dpi=110))
    plt.close(fig)
    return path


def _fig11(results: pd.DataFrame, path: Path) -> Path:
    table = results[results["metric"] == "normalised_return"]
    methods = list(dict.fromkeys(table["method"]))
    fig, ax = plt.subplots(figsize=(7, 3.8))
    width = 0.38
    for k, scenario in enumerate(SCENARIOS):
        t = table[table["scenario"] == scenario].set_index("method").loc[methods]
        x = np.arange(len(methods)) + (k - 0.5) * width
        ax.bar(x, t["mean"], width, yerr=[t["mean"] - t["ci95_low"], t["ci95_high"] - t["mean"]],
               capsize=4, label=SCENARIO_TITLES[scenario], color=["0.55", "0.8"][k], edgecolor="black")
    ax.set_xticks(np.arange(len(methods)), methods)
    ax.axhline(100, color="black", ls=":", lw=1)
    ax.set_ylabel("normalised test return (max 100)")
    ax.set_title("normalised reward on held-out test seeds (95% hierarchical bootstrap over seeds and episodes)",
                 fontsize=9)
    ax.legend(fontsize=8)
    fig.tight_layout()
    atomic_write_with(path, lambda f: fig.savefig(f, format=path.suffix[1:], dpi=110))
    plt.close(fig)
    return path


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
                     "test_time_10_episodes_s": 10 * per_episode, "paper_testing_time_s": paper_test})
    return pd.DataFrame(rows)


def _replay_figures(plan, figures: Path) -> dict[str, Path]:
    out = {}
    names = {"car_following": "fig12_car_following.png", "collision": "fig13_collision.png"}
    for label, (fcd, test_seed) in _featured_fcds(plan).items():
        name = names[label]
        method = json.loads((fcd.parent / "evaluation.json").read_text())["policy"]
        who = method if method == "reference" else f"{method}, training seed {plan.seeds[0]}"
        what = "long car following (A)" if label == "car_following" else "a collision (B)"
        title = f"Fig. {name[3:5]}: {what}; {who}, test seed {test_seed}"
        _, folder = replay(fcd, fcd.parent / "replay", animate=False, title=title)
        target = figures / name
        target.write_bytes((folder / "space_time.png").read_bytes())
        out[label] = target
    return out


def _fmt(row) -> str:
    if np.isnan(row["mean"]):
        return "- (no episode)"
    return f"{short_number(row['mean'])} [{short_number(row['ci95_low'])}, {short_number(row['ci95_high'])}]"


def _fmt_rate(row) -> str:
    return f"{row['mean']:.3g} [{row['ci95_low']:.3g}, {row['ci95_high']:.3g}] ({round(row['mean'] * row['n'])}/{row['n']})"


def _verdict(a: dict, b: dict) -> str:
    """'a is higher than b' holds when their 95% intervals do not overlap in a's favour."""
    if np.isnan(a["ci95_low"]) or np.isnan(b["ci95_low"]):
        return "not shown (too few episodes to compare)"
    if a["ci95_low"] > b["ci95_high"]:
        return "agrees"
    if a["ci95_high"] < b["ci95_low"]:
        return "does not agree (the opposite holds)"
    return "not shown (the 95% intervals overlap)"


def _no_more_collisions(a: dict, b: dict) -> str:
    if a["mean"] <= b["mean"]:
        return "agrees"
    if a["ci95_low"] > b["ci95_high"]:
        return "does not agree"
    return "not shown (the 95% intervals overlap)"


def write_figures_and_report(plan) -> Path:
    figures = plan.out / "figures"
    figures.mkdir(parents=True, exist_ok=True)
    curves = _curves(plan)
    _curve_figure(plan, curves, figures / "fig5_normalised_reward.png", [("normalised_return", "normalised return")],
                  "normalised average reward per training episode")
    _curve_figure(plan, curves, figures / "fig6_speed_distance.png",
                  [("mean_speed", "mean speed (m/s)"), ("distance", "distance travelled (m)")],
                  "ego speed and travelled distance per training episode")
    _, stops = _fig7(plan, curves, figures / "fig7_collisions.png")
    _fig8(plan, figures / "fig8_actions.png")
    _curve_figure(plan, curves, figures / "fig9_td_error.png", [("mean_abs_td_error", "mean |TD error|")],
                  "mean Q discrepancy (|TD error|) during training", methods=list(plan.methods))
    _fig10(plan, figures / "fig10_accumulated_reward.png")
    results = _test_tables(plan)
    atomic_write_text(plan.out / "test_results.csv", results.to_csv(index=False))
    _fig11(results, figures / "fig11_test_reward.png")
    replays = _replay_figures(plan, figures)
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
    for sc in SCENARIOS:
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
    lines += ["## Table I", "", "| method | training (ours) | training (paper) | test, 10 episodes (ours) | "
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
            claims.append((f"{m} {claim}", f"{m} {_fmt(a)} vs reference {_fmt(b)}", _verdict(a, b)))
        a, b = get("paper", m, "collision"), get("paper", "reference", "collision")
        claims.append((f"{m} collides no more than the reference model on test seeds",
                       f"{m} {_fmt_rate(a)} vs reference {_fmt_rate(b)}", _no_more_collisions(a, b)))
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
                       f"{_fmt_rate(get('adaptability', m, 'collision'))}", _verdict(a, b)))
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
                cells.append(f"{'met' if _verdict(a, b) == 'agrees' else 'missed'} ({_fmt(a)} vs {_fmt(b)})")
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
