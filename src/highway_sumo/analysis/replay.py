"""Replaying an episode from its FCD alone: metrics, a space-time picture and an animation.

A network's FCD is first mapped onto the road's coordinates (:func:`on_road`). Metrics (ego = the
vehicle ``ego``): mean speed (time average over the samples after t = 0),
distance, lane changes, time in each lane, minimum gap and time headway to the leader, minimum
time-to-collision, harsh-braking time, and the time and partner of a collision, found as the first
instant the ego's footprint overlaps another vehicle's.
"""

from __future__ import annotations

import json
import logging
import math
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from highway_sumo.analysis.ring_waves import is_ring, on_ring, ring_lengths, ring_measures
from highway_sumo.sim.fcd import FcdError, read_fcd
from highway_sumo.sim.sumo_files import EGO_ID
from highway_sumo.sim.road.network import NetworkRoad

log = logging.getLogger(__name__)
HARSH_BRAKING_MPS2 = -3.0  # harsher than comfortable braking; every sample below it counts


@dataclass(frozen=True)
class Footprint:
    length_m: float = 5.0
    width_m: float = 2.0


def _sample_period(fcd: pd.DataFrame) -> float:
    times = np.unique(fcd["time"].to_numpy())
    return float(np.median(np.diff(times))) if len(times) > 1 else 0.0


def _leaders(fcd: pd.DataFrame, ego: pd.DataFrame, length: float) -> pd.DataFrame:
    """Per ego sample, the nearest vehicle ahead in the ego's lane: gap, leader speed."""
    others = fcd[fcd["id"] != EGO_ID]
    merged = ego[["time", "pos", "speed", "lane_index"]].merge(
        others[["time", "id", "pos", "speed", "lane_index"]], on=["time", "lane_index"], suffixes=("", "_other"))
    merged = merged[merged["pos_other"] > merged["pos"]]
    merged["gap"] = merged["pos_other"] - length - merged["pos"]
    nearest = merged.loc[merged.groupby("time")["gap"].idxmin()]
    return nearest.rename(columns={"id": "leader", "speed_other": "leader_speed"})[
        ["time", "leader", "gap", "speed", "leader_speed"]]


def first_overlap(fcd: pd.DataFrame, footprint: Footprint) -> tuple[float, str] | None:
    """The first (time, vehicle) whose footprint overlaps the ego's (boxes along x and y)."""
    ego = fcd[fcd["id"] == EGO_ID][["time", "x", "y"]]
    pairs = ego.merge(fcd[fcd["id"] != EGO_ID][["time", "id", "x", "y"]], on="time", suffixes=("", "_other"))
    # x is the front bumper, the car extends `length` behind it
    overlap = (np.abs(pairs["x"] - pairs["x_other"]) < footprint.length_m) & (
        np.abs(pairs["y"] - pairs["y_other"]) < footprint.width_m)
    hits = pairs[overlap]
    if hits.empty:
        return None
    first = hits.sort_values(["time", "id"]).iloc[0]
    return float(first["time"]), str(first["id"])


def on_road(fcd: pd.DataFrame, fcd_path: Path, net: Path | None = None) -> tuple[pd.DataFrame, NetworkRoad | None]:
    """An FCD of a network in the road's coordinates (sim/road/network.py): ``pos`` the distance along the
    ego's route and ``lane_index`` the road lane, so that the metrics and pictures read it as they read the
    straight road's (whose FCD is returned as it is, with None). The net is ``net``, else the one SUMO
    names in an XML FCD's header (a CSV or Parquet FCD has none); the ego's route, the edges it drove.
    Rows off the road are dropped."""
    edges = fcd["lane"].astype(str).str.rsplit("_", n=1).str[0]
    if edges.nunique() <= 1:
        return fcd, None
    if net is None:
        named = re.search(rb'<net-file value="([^"]+)"', fcd_path.read_bytes()[:4096])
        if named is None and is_ring(edges):  # a ring's CSV or Parquet: the shipped ring's net, checked below
            net = shipped_ring_net()
            log.warning("%s names no net file: read on the shipped ring's (configs/env/ring.yaml); pass --net for "
                        "a ring of another length", fcd_path)
            return on_ring(fcd, _lengths_holding(fcd, edges, ring_lengths(net), fcd_path)), None
        if named is None:
            raise FcdError(f"{fcd_path}: its vehicles drive several edges of a network, and nothing names the "
                           "network's net file to map them: pass --net NET.net.xml (a CSV or Parquet FCD has no "
                           "header that names it)")
        net = Path(named.group(1).decode())
        if not net.is_file():
            raise FcdError(f"{fcd_path}: its header names the net file {net}, which is not there (moved, or a "
                           "temporary file of the run): pass --net NET.net.xml")
    elif not Path(net).is_file():
        raise FcdError(f"--net {net}: no such file")
    if is_ring(edges):  # the ring road's: centred on the ego, round and round (analysis/ring_waves.py)
        return on_ring(fcd, ring_lengths(Path(net))), None
    driven = edges[fcd["id"] == EGO_ID]
    route = tuple(dict.fromkeys(e for e in driven if not e.startswith(":")))
    road = NetworkRoad(Path(net), route)
    lanes = fcd["lane"].astype(str).map(road.lanes_by_id)
    kept = lanes.notna()
    fcd, lanes = fcd[kept].copy(), lanes[kept]
    fcd["pos"] = [where.offset for where in lanes] + fcd["pos"]
    fcd["lane_index"] = [where.road_lane for where in lanes]
    return fcd, road


def shipped_ring_net() -> Path:
    """The net file of the shipped ring road (built once into the cache, as an episode of it builds it)."""
    from highway_sumo.config import load_config
    from highway_sumo.sim.sumo_files import scenario_files

    return scenario_files(load_config("ring")).net


def _lengths_holding(fcd: pd.DataFrame, edges: pd.Series, lengths: dict[str, float], fcd_path: Path) -> dict:
    """``lengths``, where every car's position on each edge lies within them (else the FCD is of another ring)."""
    longest = fcd["pos"].groupby(edges).max()
    beyond = [edge for edge, pos in longest.items() if pos > lengths.get(edge, float("inf")) + 0.5]
    if beyond:
        raise FcdError(f"{fcd_path}: its cars drive beyond the shipped ring's edges ({', '.join(beyond)}): it is a "
                       "ring of another length; pass --net NET.net.xml")
    return lengths


def fcd_metrics(fcd: pd.DataFrame, footprint: Footprint = Footprint()) -> dict:
    ego = fcd[fcd["id"] == EGO_ID].sort_values("time")
    dt = _sample_period(fcd)
    after_start = ego[ego["time"] > ego["time"].iloc[0]]
    lanes = ego["lane_index"].to_numpy()
    leaders = _leaders(fcd, ego, footprint.length_m)
    closing = leaders[leaders["speed"] > leaders["leader_speed"]]
    ttc = (closing["gap"] / (closing["speed"] - closing["leader_speed"])).clip(lower=0)
    headway = (leaders["gap"] / leaders["speed"]).where(leaders["speed"] > 0.1)
    collision = first_overlap(fcd, footprint)
    return {
        "duration_s": float(ego["time"].iloc[-1] - ego["time"].iloc[0]),
        "mean_speed": float(after_start["speed"].mean()) if len(after_start) else float(ego["speed"].iloc[0]),
        "distance": float(ego["pos"].iloc[-1] - ego["pos"].iloc[0]),
        "lane_changes": int(np.count_nonzero(np.diff(lanes))),
        **{f"time_in_lane_{int(k)}_s": float(n * dt) for k, n in
           zip(*np.unique(after_start["lane_index"].to_numpy(), return_counts=True))},
        "min_gap_m": float(leaders["gap"].min()) if len(leaders) else float("nan"),
        "min_time_headway_s": float(headway.min()) if headway.notna().any() else float("nan"),
        "min_ttc_s": float(ttc.min()) if len(ttc) else float("inf"),
        "harsh_braking_s": float((ego["acceleration"] < HARSH_BRAKING_MPS2).sum() * dt),
        "collision": collision is not None,
        "collision_time_s": collision[0] if collision else None,
        "collision_partner": collision[1] if collision else None,
    }


def replay(fcd_path: str | Path, out_dir: str | Path | None = None, actions: str | Path | None = None,
           seed: int | None = None, animate: bool = True, footprint: Footprint = Footprint(),
           title: str | None = None, progress: bool = False, net: str | Path | None = None,
           from_s: float | None = None) -> tuple[dict, Path]:
    """Metrics, a space-time PNG and an animation of one recorded episode, written into ``out_dir``
    (default: ``replay/STEM/`` beside the FCD file, so that a folder of FCD files stays one of FCD files).
    ``net``: the network's net file, for a network's FCD whose header does not name it. A ring road's FCD
    also gets the traffic's measures (``ring``, from the samples after ``from_s``: its warm-up) and the
    ring's space-time picture, ``ring.png`` (``from_s`` None: the shipped ring's warm-up, where the FCD lasts
    longer). Every input is read and checked, and the output proved
    writable, before anything is written."""
    from highway_sumo.analysis.episode_figures import animate_episode, ring_space_time_diagram, space_time_diagram
    from highway_sumo.files import ensure_writable, write_json

    fcd_path = Path(fcd_path)
    if from_s is not None and not (math.isfinite(from_s) and from_s >= 0):
        raise FcdError(f"--from-s {from_s}: give a time in seconds, finite and at least 0")
    fcd, road = on_road(read_fcd(fcd_path, require=EGO_ID), fcd_path, None if net is None else Path(net))
    if actions and seed is None:  # evaluate names each episode's FCD fcd_SEED.xml
        named = re.fullmatch(r"fcd_(\d+)", fcd_path.stem)
        seed = int(named.group(1)) if named else None
    action_table = read_actions(actions, seed) if actions else None
    metrics = fcd_metrics(fcd, footprint)
    ring = "ring_pos" in fcd.columns
    if ring:
        end = float(fcd["time"].max())
        if from_s is None:  # the warm-up is the ring's traffic alone: its measures start when the ego's driver does
            from_s = ring_warmup_s() if end > ring_warmup_s() else 0.0
            log.warning("a ring road's FCD: its traffic measures from %g s on (the shipped ring's traffic.warmup_s, "
                        "when the ego's driver took over); --from-s sets another start", from_s)
        if from_s >= end:
            raise FcdError(f"--from-s {from_s:g}: at or past the end of {fcd_path}, {end:g} s")
        metrics["ring"] = ring_measures(fcd, from_s)
    out = ensure_writable(Path(out_dir) if out_dir else fcd_path.parent / "replay" / fcd_path.stem)
    write_json(out / "metrics.json", {"fcd": str(fcd_path), **metrics})
    if title is None:
        title = _title(fcd_path, seed, actions)
    space_time_diagram(fcd, out / "space_time.png", collision=metrics["collision_time_s"], title=title)
    if ring:
        ring_space_time_diagram(fcd, out / "ring.png", control_from_s=from_s, title=title)
    if animate:
        animate_episode(fcd, out / "episode.gif", footprint, actions=action_table, progress=progress, road=road,
                        collision=metrics["collision_time_s"])
    return metrics, out


def ring_warmup_s() -> float:
    from highway_sumo.config import load_config

    return float(load_config("ring").traffic.warmup_s)


def _title(fcd_path: Path, seed: int | None, actions: str | Path | None) -> str:
    """The file, the episode's seed, and the policy that drove it where evaluate's evaluation.json says."""
    named = re.fullmatch(r"fcd_(\d+)", fcd_path.stem)
    seed = seed if seed is not None else int(named.group(1)) if named else None
    parts = [fcd_path.name] + ([f"seed {seed}"] if seed is not None else [])
    about = Path(actions).parent / "evaluation.json" if actions else None
    if about is not None and about.is_file():
        try:
            parts.append(f"policy {json.loads(about.read_text())['policy']}")
        except (ValueError, KeyError):
            pass  # a hand-made folder: the title does without
    return ", ".join(parts)


def read_actions(path: str | Path, seed: int | None = None) -> pd.DataFrame:
    """An ``actions.csv`` of ``evaluate`` (columns step and action; seed to pick one episode)."""
    path = Path(path)
    try:
        table = pd.read_csv(path)
    except (OSError, UnicodeDecodeError, pd.errors.ParserError, pd.errors.EmptyDataError) as err:
        raise FcdError(f"{path}: not a readable actions table ({getattr(err, 'strerror', None) or err})") from None
    needed = ["step", "action"] + (["seed"] if seed is not None else [])
    missing = [c for c in needed if c not in table.columns]
    if missing:
        raise FcdError(f"{path}: not an actions table of evaluate: columns {missing} are missing")
    if seed is not None:
        table = table[table["seed"] == seed]
        if table.empty:
            raise FcdError(f"{path}: no actions of seed {seed}")
    elif "seed" in table.columns and table["seed"].nunique() > 1:  # their labels would mix two episodes
        seeds = sorted(table["seed"].unique())
        raise FcdError(f"{path} holds the actions of {len(seeds)} episodes (seeds {seeds[0]}..{seeds[-1]}): pass "
                       "--seed to say which one the FCD file records")
    actions = pd.to_numeric(table["action"], errors="coerce")
    if actions.isna().any() or not actions.between(0, 4).all():
        raise FcdError(f"{path}: an action is not one of the meta-actions 0..4")
    return table
