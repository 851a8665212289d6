"""Pictures of an episode from its FCD, rendered headless (matplotlib's Agg backend).

- ``space_time_diagram``: position relative to the ego against time for every car that came
  within ``window_m`` of it, coloured by its lane (a line crossing 0 is an overtake), the ego being
  the orange line at 0; below, the ego's lane and speed; a collision is marked.
- ``animate_episode``: a top-down view that follows the ego (orange), with time, speed and, when
  an action table is given, the meta-action, written as GIF (Pillow) or MP4 (ffmpeg, if present).
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
from matplotlib import animation  # noqa: E402
from matplotlib.patches import Rectangle  # noqa: E402

from highway_sumo.env.actions import MetaAction  # noqa: E402
from highway_sumo.sim.network import EGO_ID  # noqa: E402

EGO_COLOUR = "tab:orange"
LANE_COLOURS = ["tab:green", "tab:blue", "tab:purple", "tab:brown", "tab:pink", "tab:olive", "tab:cyan", "tab:gray"]


def space_time_diagram(fcd: pd.DataFrame, path: Path, window_m: float = 150.0,
                       collision: float | None = None, title: str | None = None) -> Path:
    ego = fcd[fcd["id"] == EGO_ID].sort_values("time")
    ego_pos = ego.set_index("time")["pos"]
    others = fcd[fcd["id"] != EGO_ID].copy()
    others["rel"] = others["pos"] - others["time"].map(ego_pos)
    near_ids = others.loc[others["rel"].abs() <= window_m, "id"].unique()

    fig, (ax, ax_lane) = plt.subplots(2, 1, figsize=(10, 7), sharex=True, gridspec_kw={"height_ratios": [3, 1]})
    for vid in near_ids:
        track = others[others["id"] == vid]
        for _, seg in track.groupby((track["lane_index"].diff() != 0).cumsum()):
            colour = LANE_COLOURS[int(seg["lane_index"].iloc[0]) % len(LANE_COLOURS)]
            ax.plot(seg["time"], seg["rel"], color=colour, lw=1.0, alpha=0.8)
    ax.axhline(0.0, color=EGO_COLOUR, lw=2.5, label="ego")
    for k, colour in enumerate(LANE_COLOURS[: int(fcd["lane_index"].max()) + 1]):
        ax.plot([], [], color=colour, label=f"lane {k}")
    if collision is not None:
        ax.plot([collision], [0.0], "rx", ms=14, mew=3, label=f"collision at {collision:.2f} s")
    ax.set_ylim(-window_m, window_m)
    ax.set_ylabel("position relative to the ego (m)")
    heading = f"space-time diagram: ego and the {len(near_ids)} cars within {window_m:.0f} m of it"
    ax.set_title(heading if title is None else f"{title}\n{heading}", fontsize=10)
    ax.legend(loc="upper left", fontsize=8)
    ax.grid(alpha=0.3)
    ax_lane.step(ego["time"], ego["lane_index"], where="post", color=EGO_COLOUR, lw=2)
    ax_lane.set_ylabel("ego lane")
    ax_lane.set_yticks(range(int(fcd["lane_index"].max()) + 1))
    ax_speed = ax_lane.twinx()
    ax_speed.plot(ego["time"], ego["speed"], color="black", lw=1)
    ax_speed.set_ylabel("ego speed (m/s)")
    ax_lane.set_xlabel("time (s)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def animate_episode(fcd: pd.DataFrame, path: Path, footprint, actions: pd.DataFrame | None = None,
                    fps: int = 5, view_m: tuple[float, float] = (-60.0, 140.0)) -> Path:
    times = np.unique(fcd["time"].to_numpy())
    period = float(np.median(np.diff(times))) if len(times) > 1 else 1.0
    stride = max(1, round(1.0 / (fps * period)))  # real time at `fps` frames a second
    frames = times[::stride]
    if frames[-1] != times[-1]:
        frames = np.append(frames, times[-1])  # always show the last instant (a collision)
    by_time = {t: g for t, g in fcd.groupby("time")}
    lanes = int(fcd["lane_index"].max()) + 1
    y_lo, y_hi = fcd["y"].min() - 3, fcd["y"].max() + 3
    action_at = None
    if actions is not None and len(actions):
        action_at = actions.sort_values("step")[["step", "action"]].to_numpy()

    fig, ax = plt.subplots(figsize=(12, 1.9))
    fig.subplots_adjust(left=0.02, right=0.99, top=0.82, bottom=0.16)

    def draw(t):
        ax.clear()
        now = by_time[t]
        ego = now[now["id"] == EGO_ID].iloc[0]
        ax.set_xlim(ego["x"] + view_m[0], ego["x"] + view_m[1])
        ax.set_ylim(y_lo, y_hi)
        ax.set_aspect("equal")  # cars look like cars: 5 m x 2 m
        ax.set_facecolor("0.35")
        lane_ys = sorted(fcd.groupby("lane_index")["y"].median())
        for k in range(lanes - 1):
            ax.axhline((lane_ys[k] + lane_ys[k + 1]) / 2, color="white", ls="--", lw=0.8)
        for _, car in now.iterrows():
            is_ego = car["id"] == EGO_ID
            ax.add_patch(Rectangle((car["x"] - footprint.length_m, car["y"] - footprint.width_m / 2),
                                   footprint.length_m, footprint.width_m,
                                   color=EGO_COLOUR if is_ego else "tab:green", ec="black", lw=0.5))
        label = f"t = {t:5.1f} s   ego speed {ego['speed']:5.1f} m/s   lane {int(ego['lane_index'])}"
        if action_at is not None:
            k = np.searchsorted(action_at[:, 0], np.floor(t) + 1, side="left")
            if k < len(action_at):
                label += f"   action {MetaAction(int(action_at[k, 1])).name}"
        ax.set_title(label, fontsize=10, family="monospace")
        ax.set_yticks([])

    anim = animation.FuncAnimation(fig, draw, frames=frames, interval=1000 / fps)
    if path.suffix == ".mp4" and animation.writers.is_available("ffmpeg"):
        anim.save(path, writer=animation.FFMpegWriter(fps=fps))
    else:
        path = path.with_suffix(".gif")
        anim.save(path, writer=animation.PillowWriter(fps=fps))
    plt.close(fig)
    return path
