"""How hard do the surrounding cars brake in the first simulated second? Our SUMO scenario (with and
without ``traffic.safe_start``, and the per-lane rows) beside highway-env's highway-v0 configured like
the paper (3 lanes, 30 cars, 20 Hz; ``pip install -e '.[bench]'``), on the same 50 seeds.

    python scripts/bench/start_braking.py [--seeds 50]

Each SUMO variant runs in its own process (libsumo: one simulation per process).
"""

from __future__ import annotations

import argparse
import multiprocessing as mp

import numpy as np

from highway_sumo.seeds import TEST_SEED_BASE

VARIANTS = {
    "highway_env placement, safe_start (default)": {},
    "highway_env placement, no safe_start": {"traffic": {"safe_start": False}},
    "per-lane rows (before issue 8)": {"traffic": {"placement": "per_lane", "vehicles_per_lane": 10}},
}


def sumo_worst(overrides: dict, seeds: int) -> tuple[np.ndarray, float]:
    from highway_sumo.env.highway_env import HighwaySumoEnv

    env = HighwaySumoEnv(**overrides)
    v, worst, speeds = env.sim.traci.vehicle, [], []
    try:
        for seed in range(TEST_SEED_BASE, TEST_SEED_BASE + seeds):
            env.reset(seed=seed)
            w = 0.0
            for _ in range(env.config.simulation.steps_per_action):
                env.sim.advance(1)
                w = min(w, min(v.getAcceleration(c) for c in v.getIDList() if c != "ego"))
            worst.append(w)
            env.sim.advance(9 * env.config.simulation.steps_per_action)
            speeds.append(np.mean([v.getSpeed(c) for c in v.getIDList() if c != "ego"]))
    finally:
        env.close()
    return np.array(worst), float(np.mean(speeds))


def highway_env_worst(seeds: int) -> np.ndarray | None:
    try:
        import gymnasium as gym
        import highway_env  # noqa: F401
    except ImportError:
        return None
    env = gym.make("highway-v0", config={"lanes_count": 3, "vehicles_count": 30, "duration": 100,
                                          "simulation_frequency": 20, "policy_frequency": 1})
    worst = []
    for seed in range(seeds):
        env.reset(seed=seed)
        road, w = env.unwrapped.road, 0.0
        for _ in range(20):
            road.act()
            road.step(1 / 20)
            w = min(w, min(vehicle.action["acceleration"] for vehicle in road.vehicles[1:]))
        worst.append(w)
    env.close()
    return np.array(worst)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=50)
    args = parser.parse_args()
    ctx = mp.get_context("spawn")
    with ctx.Pool(1, maxtasksperchild=1) as pool:  # a fresh process, so a fresh libsumo, per variant
        for name, overrides in VARIANTS.items():
            worst, speed = pool.apply(sumo_worst, (overrides, args.seeds))
            print(f"SUMO, {name:45s} worst {worst.min():7.3f} m/s2, seeds braking harder than 5: "
                  f"{int((worst < -5 - 1e-3).sum())}/{len(worst)}, traffic speed after 10 s {speed:.1f} m/s")
    hw = highway_env_worst(args.seeds)
    if hw is None:
        print("highway-env not installed: pip install -e '.[bench]'")
    else:
        print(f"highway-env highway-v0 like the paper                  worst {hw.min():7.3f} m/s2, seeds braking "
              f"harder than 5: {int((hw < -5).sum())}/{len(hw)}")


if __name__ == "__main__":
    main()
