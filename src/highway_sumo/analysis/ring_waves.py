"""The ring road's FCD and its traffic-level measures: how strong its stop-and-go waves are.

:func:`on_ring` maps a ring's FCD (sim/road/ring.py: edges ``bottom``, ``right``, ``top``,
``left``) onto the coordinates the simulation uses (sim/road/ring.py): ``ring_pos``, the distance round
the ring, and ``pos``, centred on the ego (the ego's grows without end, every other car within half a
ring of it), so that the replay's metrics, space-time diagram and animation read it as a straight
road's. :func:`ring_measures` are the measures of the whole traffic, from the samples after ``since_s``
(the ring's warm-up: ``traffic.warmup_s``):

- ``mean_speed``: over every car and instant; ``flow_veh_per_h``: density times mean speed;
- ``speed_spread``: the spread of the speeds across the cars at one instant, averaged over the instants;
- ``stop_and_go``: each car's speed standard deviation over time, averaged over the cars (the ego-free
  measure of the waves: 0 on a uniform ring);
- ``others_hard_braking_share``: the share of the other cars' samples that brake harder than
  ``braking_threshold_mps2``, and ``others_hardest_braking_mps2``: what the controlled car makes the
  human cars do.

Stopping the ring stops its waves too: a verdict on damping reads ``stop_and_go`` beside the flow
(:func:`damps_waves`), never alone.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import sumolib

from highway_sumo.sim.fcd import per_km
from highway_sumo.sim.road.ring import RING_EDGES
from highway_sumo.sim.road.ring import centred
from highway_sumo.sim.sumo_files import EGO_ID

RING_BRAKING_THRESHOLD_MPS2 = 1.5  # the ring's IDM b (configs/env/ring.yaml): braking harder than comfortable


def is_ring(edges: pd.Series) -> bool:
    """Whether an FCD's edges are the built-in ring's."""
    return set(edges.unique()) <= set(RING_EDGES)


def ring_lengths(net: Path) -> dict[str, float]:
    """Each of the ring's edges' length, from its net file."""
    road = sumolib.net.readNet(str(net))
    return {edge: road.getEdge(edge).getLength() for edge in RING_EDGES}


def on_ring(fcd: pd.DataFrame, lengths: dict[str, float]) -> pd.DataFrame:
    """The FCD with ``ring_pos`` (round the ring) and ``pos`` centred on the ego, every car in lane 0."""
    offsets = dict(zip(RING_EDGES, np.cumsum([0.0] + [lengths[e] for e in RING_EDGES[:-1]])))
    length = sum(lengths.values())
    fcd = fcd.copy()
    edge = fcd["lane"].astype(str).str.rsplit("_", n=1).str[0]
    fcd["ring_pos"] = edge.map(offsets) + fcd["pos"]
    ego = fcd[fcd["id"] == EGO_ID].sort_values("time")
    steps = centred(np.diff(ego["ring_pos"].to_numpy()), 0.0, 0.0, length)  # never half a ring in one sample
    unwrapped = pd.Series(ego["ring_pos"].iloc[0] + np.concatenate([[0.0], np.cumsum(steps)]),
                          index=ego["time"].to_numpy())
    ego_ring = pd.Series(ego["ring_pos"].to_numpy(), index=ego["time"].to_numpy())
    fcd = fcd[fcd["time"].isin(ego_ring.index)]
    centre, centre_ring = fcd["time"].map(unwrapped), fcd["time"].map(ego_ring)
    fcd["pos"] = centred(fcd["ring_pos"], centre_ring, centre, length)
    fcd["lane_index"] = 0
    fcd.attrs["ring_length_m"] = length
    return fcd


def ring_measures(fcd: pd.DataFrame, since_s: float = 0.0,
                  braking_threshold_mps2: float = RING_BRAKING_THRESHOLD_MPS2) -> dict:
    """The traffic-level measures of an :func:`on_ring` FCD from the samples after ``since_s``."""
    window = fcd[fcd["time"] > since_s]
    if window.empty:
        raise ValueError(f"the FCD has no sample after {since_s:g} s (it ends at {fcd['time'].max():g} s)")
    length = fcd.attrs["ring_length_m"]
    cars = window["id"].nunique()
    mean_speed = float(window["speed"].mean())
    others = window[window["id"] != EGO_ID]
    braking = -others["acceleration"] if "acceleration" in others else pd.Series(dtype=float)
    return {
        "cars": int(cars),
        "ring_length_m": float(length),
        "measured_s": float(window["time"].max() - window["time"].min()),
        "mean_speed": mean_speed,
        "flow_veh_per_h": cars / length * mean_speed * 3600.0,
        "speed_spread": float(window.groupby("time")["speed"].std(ddof=0).mean()),
        "stop_and_go": float(window.groupby("id")["speed"].std(ddof=0).mean()),
        "ego_mean_speed": float(window.loc[window["id"] == EGO_ID, "speed"].mean()),
        "others_hard_braking_share": float((braking > braking_threshold_mps2).mean()) if len(braking) else float("nan"),
        "others_hardest_braking_mps2": float(braking.max()) if len(braking) else float("nan"),
        "fuel_g_per_km": per_km(window, "fuel"),  # every car's, SUMO's emissions device (sumo.fcd_emissions)
        "co2_g_per_km": per_km(window, "CO2"),
    }


def damps_waves(measures: dict, human: dict, stop_and_go_ratio: float = 0.5, flow_ratio: float = 1.0) -> bool:
    """Whether a controlled car damped the ring's waves against the all-human ring of the same seeds: its
    stop-and-go at most ``stop_and_go_ratio`` of the humans' while the flow stays at least ``flow_ratio`` of
    theirs (a car that stops the ring has no waves either)."""
    return (measures["stop_and_go"] <= stop_and_go_ratio * human["stop_and_go"]
            and measures["flow_veh_per_h"] >= flow_ratio * human["flow_veh_per_h"])
