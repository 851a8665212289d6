"""The study's own figures (the paper's Fig. 5-13) from the files a finished study wrote.

Bands are the min-max range over seeds of a per-episode rolling mean (``ROLLING`` episodes), lines
their mean. The pictures of one recorded episode are episode_figures.py's.
"""

from __future__ import annotations

import json
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from highway_sumo.analysis.episode_figures import save_figure  # noqa: E402
from highway_sumo.analysis.replay import replay  # noqa: E402
from highway_sumo.env.actions import MetaAction  # noqa: E402
from highway_sumo.env.reward import Reward  # noqa: E402
from highway_sumo.evaluation.evaluate import TEST_SETS  # noqa: E402

ROLLING = 50
SCENARIO_TITLES = {"paper": "paper scenario, held-out seeds (section IV.C)",
                   "adaptability": "denser, slower traffic (beyond the paper)"}
COLOURS = {"reference": "tab:gray", "dqn": "tab:blue", "ddqn": "tab:red"}


def _colour(method: str) -> str:
    return COLOURS.get(method, "tab:green")


def rolling_window(episodes: int) -> int:
    """The rolling mean's window: ROLLING episodes, fewer for a short (quick) run."""
    return max(1, min(ROLLING, episodes // 5 or 1))


def _band(ax, tables: list[pd.DataFrame], column: str, label: str, colour: str) -> None:
    if label == "reference":  # it does not learn: its level over the episodes it drove, and their spread
        values = np.concatenate([t[column].astype(float).to_numpy() for t in tables])
        ax.axhline(np.mean(values), color=colour, ls="-.", label=f"reference (mean of {len(values)} episodes)")
        return
    n = min(len(t) for t in tables)
    window = rolling_window(n)
    series = []
    for t in tables:
        x = t[column].astype(float).iloc[:n].reset_index(drop=True)
        series.append(x.rolling(window, min_periods=1).mean())
    data = np.vstack([s.to_numpy() for s in series])
    episodes = np.arange(1, n + 1)
    ax.plot(episodes, data.mean(axis=0), color=colour, label=label)
    if len(tables) > 1:
        ax.fill_between(episodes, data.min(axis=0), data.max(axis=0), color=colour, alpha=0.2)


def curve_figure(curves, path: Path, panels: list[tuple[str, str]], title: str,
                 methods: list[str] | None = None) -> Path:
    fig, axes = plt.subplots(len(panels), 1, figsize=(9, 3.4 * len(panels)), sharex=True, squeeze=False)
    for ax, (column, ylabel) in zip(axes[:, 0], panels):
        for method in methods or curves:
            _band(ax, curves[method], column, method, _colour(method))
        ax.set_ylabel(ylabel)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    axes[-1, 0].set_xlabel("training episode")
    learners = [m for m in (methods or curves) if m != "reference"]
    window = rolling_window(min((len(t) for m in learners for t in curves[m]), default=ROLLING))
    seeds = max((len(curves[m]) for m in learners), default=1)
    band = "; band: min-max over seeds" if seeds > 1 else "; one seed: no band"
    axes[0, 0].set_title(title + f" (rolling mean over {window} episodes{band})", fontsize=9)
    fig.tight_layout()
    save_figure(fig, path)
    return path


def fig7(curves, stops: dict, path: Path) -> Path:
    fig, ax = plt.subplots(figsize=(9, 3.6))
    for method, tables in curves.items():
        _band(ax, tables, "collision", method, _colour(method))
        known = [s for s in stops[method] if s is not None]
        if len(known) == len(tables):
            ax.axvline(np.mean(known), color=_colour(method), ls="--", lw=1)
    ax.set_ylabel("collision rate")
    ax.set_xlabel("training episode")
    ax.set_title("collisions per episode (dashed: the episode after which a method stops colliding)", fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    save_figure(fig, path)
    return path


def fig8(plan, path: Path) -> Path:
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
    save_figure(fig, path)
    return path


def featured_fcds(plan) -> dict[str, tuple[Path, int]]:
    """The FCD file and test seed of episodes A (Fig. 12, long car following) and B (Fig. 13, a
    collision), where the study recorded them (``fcd/{label}/fcd_{seed}.xml``)."""
    featured = {}
    for label in ("car_following", "collision"):
        fcds = sorted((plan.out / "fcd" / label).glob("fcd_*.xml"))
        if fcds:
            featured[label] = (fcds[0], int(fcds[0].stem.split("_")[-1]))
    return featured


def fig10(plan, path: Path) -> Path:
    """The paper's Fig. 10 as its text reads it: the reward accumulated step by step within the two
    test episodes A and B it discusses, for every method (training seed ``plan.seeds[0]``)."""
    reward = Reward(plan.env)
    featured = featured_fcds(plan)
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
    save_figure(fig, path)
    return path


def fig11(results: pd.DataFrame, path: Path) -> Path:
    table = results[results["metric"] == "normalised_return"]
    methods = list(dict.fromkeys(table["method"]))
    fig, ax = plt.subplots(figsize=(7, 3.8))
    width = 0.38
    for k, scenario in enumerate(TEST_SETS):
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
    save_figure(fig, path)
    return path


def replay_figures(plan, figures: Path) -> dict[str, Path]:
    out = {}
    names = {"car_following": "fig12_car_following.png", "collision": "fig13_collision.png"}
    for label, (fcd, test_seed) in featured_fcds(plan).items():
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
