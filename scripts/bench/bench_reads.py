"""How to read every vehicle's state from libsumo fastest: one getter per vehicle and quantity
(what sim/simulation.py does) against variable subscriptions read with one
``getAllSubscriptionResults`` call, side by side on the paper scenario.

    python scripts/bench/bench_reads.py [--reads 5000]

Both read lane index, lane position and speed of the 31 vehicles (a TrafficSnapshot's worth).
"""

from __future__ import annotations

import argparse
import time

import traci.constants as tc

from highway_sumo.env.highway_env import HighwaySumoEnv

VARIABLES = (tc.VAR_LANE_INDEX, tc.VAR_LANEPOSITION, tc.VAR_SPEED)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--reads", type=int, default=5000)
    args = parser.parse_args()
    env = HighwaySumoEnv()
    env.reset(seed=0)
    env.step(1)
    v = env.sim.traci.vehicle
    ids = list(v.getIDList())
    for vid in ids:
        v.subscribe(vid, VARIABLES)
    getters = [(vid, v.getLaneIndex(vid), v.getLanePosition(vid), v.getSpeed(vid)) for vid in ids]
    results = v.getAllSubscriptionResults()
    subscribed = [(vid, *(results[vid][k] for k in VARIABLES)) for vid in ids]
    assert getters == subscribed, "the two reads differ"

    timings = {}
    for name in ("getters", "subscriptions", "getters", "subscriptions"):  # twice, interleaved
        start = time.perf_counter()
        for _ in range(args.reads):
            if name == "getters":
                [(vid, v.getLaneIndex(vid), v.getLanePosition(vid), v.getSpeed(vid)) for vid in v.getIDList()]
            else:
                [(vid, d[tc.VAR_LANE_INDEX], d[tc.VAR_LANEPOSITION], d[tc.VAR_SPEED])
                 for vid, d in v.getAllSubscriptionResults().items()]
        timings.setdefault(name, []).append((time.perf_counter() - start) / args.reads * 1e6)
    env.close()
    for name, values in timings.items():
        print(f"{name:>14}: {min(values):6.1f} us per read of {len(ids)} vehicles")
    print(f"subscriptions / getters = {min(timings['subscriptions']) / min(timings['getters']):.2f}")


if __name__ == "__main__":
    main()
