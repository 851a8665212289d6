"""Pictures of an episode from its FCD, rendered headless (matplotlib's Agg backend).

- ``space_time_diagram``: position relative to the ego against time for every car that came
  within ``window_m`` of it, coloured by its lane (a line crossing 0 is an overtake), the ego being
  the orange line at 0; below, the ego's lane and speed; a collision is marked.
- ``ring_space_time_diagram``: a ring road's cars round the ring against time, coloured by speed;
- ``animate_episode``: the environment's top-down ``rgb_array`` frame (ego orange) redrawn from
  the recorded cars, with time, speed and, when an action table is given, the meta-action, written
  as a GIF (Pillow).
"""

from __future__ import annotations

import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
from highway_sumo.config import RoadConfig, make_config  # noqa: E402
from highway_sumo.env.actions import MetaAction  # noqa: E402
from highway_sumo.env.render import FrameRenderer  # noqa: E402
from highway_sumo.files import atomic_write_with  # noqa: E402
from highway_sumo.sim.sumo_files import EGO_ID  # noqa: E402
from highway_sumo.sim.vehicle_table import VehicleTable  # noqa: E402

EGO_COLOUR = "tab:orange"
RING_SPEED_SCALE_MPS = 10.0
MAX_FRAMES = 600  # an animation holds at most this many frames (~160 MB): 120 s of an episode at 5 frames a second
LANE_COLOURS = ["tab:green", "tab:blue", "tab:purple", "tab:brown", "tab:pink", "tab:olive", "tab:cyan", "tab:gray"]


def save_figure(fig, path: Path) -> Path:
    """A figure into ``path`` (its format from the suffix), written whole (a full disk leaves no 0-byte
    file), then closed."""
    atomic_write_with(path, lambda f: fig.savefig(f, format=path.suffix[1:], dpi=110))
    plt.close(fig)
    return path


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
    lane_line, = ax_lane.step(ego["time"], ego["lane_index"], where="post", color=EGO_COLOUR, lw=2,
                              label="ego lane (left axis; 0 the rightmost)")
    ax_lane.set_ylabel("ego lane")
    ax_lane.set_yticks(range(int(fcd["lane_index"].max()) + 1))
    ax_speed = ax_lane.twinx()
    speed_line, = ax_speed.plot(ego["time"], ego["speed"], color="black", lw=1, label="ego speed (right axis)")
    ax_speed.set_ylabel("ego speed (m/s)")
    ax_lane.legend(handles=[lane_line, speed_line], loc="lower left", fontsize=8)
    ax_lane.set_xlabel("time (s)")
    fig.tight_layout()
    save_figure(fig, path)
    return path


RING_EGO_COLOUR = "#1a3cff"


def ring_space_time_diagram(fcd: pd.DataFrame, path: Path, control_from_s: float = 0.0,
                            title: str | None = None) -> Path:
    """A ring road's space-time picture (analysis/ring_waves.py): every car's position round the ring
    against time, coloured by its speed, so that a stop-and-go wave is a dark band running backward; the
    ego's track in blue, and the instant its driver took over."""
    fig, ax = plt.subplots(figsize=(10, 5))
    others = fcd[fcd["id"] != EGO_ID]
    # one colour scale for every ring picture up to 10 m/s (the ring's waves stay below it), so that two compare
    dots = ax.scatter(others["time"], others["ring_pos"], c=others["speed"], s=0.6, cmap="RdYlGn",
                      vmin=0.0, vmax=max(float(fcd["speed"].max()), RING_SPEED_SCALE_MPS), rasterized=True)
    ego = fcd[fcd["id"] == EGO_ID]
    # blue, a colour the red-yellow-green speed scale has not (orange was lost in its 3-4 m/s band)
    ax.scatter(ego["time"], ego["ring_pos"], color=RING_EGO_COLOUR, s=2.5, label="ego", rasterized=True, zorder=3)
    if control_from_s > fcd["time"].min():
        ax.axvline(control_from_s, color="black", lw=1.5, ls="--", label=f"the ego's driver takes over ({control_from_s:g} s)")
    fig.colorbar(dots, ax=ax, label="speed (m/s)")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("position round the ring (m)")
    ax.set_ylim(0, fcd.attrs.get("ring_length_m", float(fcd["ring_pos"].max())))
    heading = f"ring road: {fcd['id'].nunique()} cars"
    ax.set_title(heading if title is None else f"{title}\n{heading}", fontsize=10)
    ax.legend(loc="upper left", fontsize=8, markerscale=8)
    fig.tight_layout()
    save_figure(fig, path)
    return path


def animate_episode(fcd: pd.DataFrame, path: Path, footprint, actions: pd.DataFrame | None = None,
                    fps: int = 5, progress: bool = False, road=None, collision: float | None = None) -> Path:
    """The env's own rgb_array frames (env/render.py, numpy) of the recorded cars, with time,
    speed, lane and the meta-action written on top and a key below (the ego's colour, the driving
    direction), saved as a GIF by Pillow. ``road``: a network's road frame (analysis/replay.py's
    on_road), whose ramps are drawn; its cars sit on their lane's centre. From ``collision`` (s) on,
    the frames are marked in red."""
    from PIL import Image, ImageDraw
    from tqdm import tqdm

    times = np.unique(fcd.loc[fcd["id"] == EGO_ID, "time"].to_numpy())  # a network's warm-up has no ego yet
    period = float(np.median(np.diff(times))) if len(times) > 1 else 1.0
    stride = max(1, round(1.0 / (fps * period)))  # real time at `fps` frames a second
    stride = max(stride, math.ceil(len(times) / MAX_FRAMES))  # bounded memory and time: longer plays faster
    frames = times[::stride]
    if frames[-1] != times[-1]:
        frames = np.append(frames, times[-1])  # always show the last instant (a collision)
    lane_y = fcd.groupby("lane_index")["y"].median()
    steps = np.diff(lane_y.to_numpy()) / np.maximum(np.diff(lane_y.index.to_numpy()), 1)
    lane_width = float(np.median(steps)) if len(steps) else RoadConfig().lane_width_m
    lane0_y = float(np.median(lane_y.to_numpy() - lane_y.index.to_numpy() * lane_width))
    if road is not None:
        lane_width, lane0_y = road.lane_width, None
    renderer = FrameRenderer(make_config(road={"lanes": int(fcd["lane_index"].max()) + 1, "lane_width_m": lane_width},
                                         vehicle={"length_m": footprint.length_m, "width_m": footprint.width_m}),
                             road)
    action_at = None
    if actions is not None and len(actions):
        action_at = actions.sort_values("step")[["step", "action"]].to_numpy()
    by_time = dict(tuple(fcd.groupby("time")))

    images = []
    for t in tqdm(frames, desc="animation", unit="frame", disable=not progress):
        now = by_time[t]
        order = np.argsort(now["id"].to_numpy() != EGO_ID, kind="stable")  # the ego first, as the env has it
        now = now.iloc[order]
        x, lateral = ((now["x"].to_numpy(), now["y"].to_numpy() - lane0_y) if road is None else
                      (now["pos"].to_numpy(), now["lane_index"].to_numpy() * lane_width))
        table = VehicleTable(ids=now["id"].tolist(), x=x, lateral=lateral,
                             vx=now["speed"].to_numpy(), vy=np.zeros(len(now)), lane=now["lane_index"].to_numpy())
        ego = now.iloc[0]
        label = f"t = {t:5.1f} s   {ego['speed']:5.1f} m/s   lane {int(ego['lane_index'])}"
        if action_at is not None:
            k = np.searchsorted(action_at[:, 0], np.floor(t) + 1, side="left")
            if k < len(action_at):
                label += f"   {MetaAction(int(action_at[k, 1])).name}"
        image = Image.fromarray(renderer.frame(table))
        draw = ImageDraw.Draw(image)
        draw.text((6, 4), label, fill=(255, 255, 255))
        draw.text((6, image.height - 14), "orange: the ego    driving direction ->", fill=(255, 255, 255))
        if collision is not None and t >= collision - 1e-9:
            draw.rectangle([0, 0, image.width - 1, image.height - 1], outline=(255, 0, 0), width=3)
            draw.text((image.width - 150, 4), f"COLLISION at {collision:.2f} s", fill=(255, 60, 60))
        images.append(image)
    path = path.with_suffix(".gif")
    atomic_write_with(path, lambda f: images[0].save(f, format="GIF", save_all=True, append_images=images[1:],
                                                     duration=round(1000 / fps), loop=0))
    return path
