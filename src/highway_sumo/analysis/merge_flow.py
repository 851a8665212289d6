"""An on-ramp merge's traffic-level measures, from an episode's FCD: how much traffic it lets through, how fast.

The window is the ego's episode: from its first sample (the flows' warm-up before it is left out) to the
FCD's end. Of every car in it (configs/env/merge.yaml's edges by default):

- ``outflow_veh_per_h``: the cars that entered ``out_edge`` (the road past the merge) in the window, per
  hour of it: the merge's throughput, the outflow of Flow's merge benchmark (Vinitsky et al. 2018);
- ``mean_speed``: over every car's samples; ``merge_mean_speed``: those on ``merge_edge`` (the stretch
  beside the acceleration lane), where the merging cars slow the road;
- ``ramp_mean_speed``: the cars that came from ``ramp_edge``, over their samples;
- ``stop_and_go``: each car's speed standard deviation over time, averaged over the cars;
- ``humans_hard_braking_share``: the share of the human cars' samples (not the ego, not ``controlled``)
  braking harder than ``braking_threshold_mps2``, and ``humans_hardest_braking_mps2``: what the
  controlled cars make the others do.

A share of cars that crawls slows the road and lets less through: :func:`improves_merge` reads the
outflow beside the mean speed against the all-human merge of the same seed (tests/analysis/test_merge_flow.py,
the negative control).
"""

from __future__ import annotations

from collections.abc import Collection

import pandas as pd

from highway_sumo.sim.fcd import per_km
from highway_sumo.sim.sumo_files import EGO_ID

MERGE_BRAKING_THRESHOLD_MPS2 = 5.0  # the paper's IDM b (configs/env/paper.yaml): braking harder than comfortable


def _edges(fcd: pd.DataFrame) -> pd.Series:
    return fcd["lane"].astype(str).str.rsplit("_", n=1).str[0]


def merge_measures(fcd: pd.DataFrame, controlled: Collection[str] = (), out_edge: str = "main_out",
                   merge_edge: str = "merge", ramp_edge: str = "ramp",
                   braking_threshold_mps2: float = MERGE_BRAKING_THRESHOLD_MPS2) -> dict:
    """The measures of one merge episode's FCD (``controlled``: the ids of the cars a policy drove)."""
    ego = fcd.loc[fcd["id"] == EGO_ID, "time"]
    if ego.empty:
        raise ValueError("the FCD has no ego: the window of a merge's measures is the ego's episode")
    since = float(ego.min())
    edges_all = _edges(fcd)  # every sample's edge, parsed once
    in_window = fcd["time"] >= since
    window, edges = fcd[in_window], edges_all[in_window]
    duration = float(window["time"].max() - since)
    if duration <= 0:
        raise ValueError(f"the FCD ends as the ego's episode begins ({since:g} s)")
    first_out = window[edges == out_edge].groupby("id")["time"].min()
    # a car already past the merge when the window opened did not pass through it in the window
    before = fcd.loc[~in_window & (edges_all == out_edge), "id"].unique()
    passed = first_out[~first_out.index.isin(before)]
    from_ramp = set(fcd.loc[edges_all == ramp_edge, "id"])
    driven = window["id"].isin(set(controlled))
    humans = window[(window["id"] != EGO_ID) & ~driven]
    braking = -humans["acceleration"]
    return {
        "measured_s": duration,
        "cars": int(window["id"].nunique()),
        "controlled_cars": int(window.loc[driven, "id"].nunique()),
        "outflow_veh_per_h": len(passed) / duration * 3600.0,
        "mean_speed": float(window["speed"].mean()),
        "merge_mean_speed": float(window.loc[edges == merge_edge, "speed"].mean()),
        "ramp_mean_speed": float(window.loc[window["id"].isin(from_ramp), "speed"].mean()),
        "stop_and_go": float(window.groupby("id")["speed"].std(ddof=0).mean()),
        "humans_hard_braking_share": float((braking > braking_threshold_mps2).mean()),
        "humans_hardest_braking_mps2": float(braking.max()),
        "fuel_g_per_km": per_km(window, "fuel"),  # every car's, SUMO's emissions device (sumo.fcd_emissions)
        "co2_g_per_km": per_km(window, "CO2"),
    }


def improves_merge(measures: dict, human: dict) -> bool:
    """Whether the merge with controlled cars let at least as much traffic through as the all-human merge of
    the same seed, at a mean speed at least theirs (a crawling share lowers both)."""
    return (measures["outflow_veh_per_h"] >= human["outflow_veh_per_h"]
            and measures["mean_speed"] >= human["mean_speed"])
