"""Environment throughput on the paper scenario, side by side in one run.

Prints policy steps per second, for a random policy and for IDLE (long, fixed episodes), of
  1. HighwaySumo-v0 (this project),
  2. bare libsumo stepping the same scenario (the same net, vehicle types and spawned traffic,
     no control, no MOBIL, no observation), with the very episode lengths of run 1, so both pay
     for the same number of resets: the floor;
  3. the floor plus what any ego control through libsumo costs at every 20 Hz step (read the
     ego's speed and lane, set its speed, read its speed, the collision count and its position:
     the calls of sim/simulation.py's step loop, no MOBIL, no observation): the most an env
     that steers the ego step by step from Python can reach;
  4. highway-env's highway-v0 configured like the paper, when highway-env is installed
     (pip install -e '.[bench]');
and the ratios. Targets: >= 150x highway-env and >= 0.9x the floor (issue 22). Runs 1-3 take turns
episode by episode in one SUMO, so that a slow spell of a shared machine slows each of them alike.

    python scripts/bench/bench_env.py [--seconds 10] [--highway-env-seconds 20] [--policies random idle]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from highway_sumo.config import load_config
from highway_sumo.env.highway_env import HighwaySumoEnv
from highway_sumo.sim.sumo_files import EGO_ID, EGO_TYPE, ROUTE_ID, TRAFFIC_TYPE, scenario_files
from highway_sumo.sim.session import sumo_arguments
from highway_sumo.sim.traffic_plan import EgoStart, plan_traffic


IDLE = 1  # the same index in highway-env's DiscreteMetaAction


def choose(policy: str, rng: np.random.Generator) -> int:
    return int(rng.integers(5)) if policy == "random" else IDLE


def bench_side_by_side(config, seconds: float, seed: int, policy: str) -> tuple[float, float, float, list[int]]:
    """Policy steps per second of HighwaySumo-v0, of the floor and of the floor with ego control, taken in
    turn episode by episode in one SUMO (so that a slow spell of a shared machine slows all three alike);
    each of the floor's episodes steps as long as ours did."""
    env = HighwaySumoEnv(config)
    traci = env.sim.traci
    rng = np.random.default_rng(seed)
    lengths, spent = [], {"ours": 0.0, "floor": 0.0, "control": 0.0}
    episode = 0
    while spent["ours"] < seconds:
        start = time.perf_counter()
        env.reset(seed=seed + episode)
        n, done = 0, False
        while not done:
            _, _, terminated, truncated, _ = env.step(choose(policy, rng))
            n += 1
            done = terminated or truncated
        spent["ours"] += time.perf_counter() - start
        lengths.append(n)
        for kind in ("floor", "control"):
            spent[kind] += bare_libsumo_episode(traci, config, seed + episode, n, ego_control=kind == "control")
        episode += 1
    env.close()
    steps = sum(lengths)
    return steps / spent["ours"], steps / spent["floor"], steps / spent["control"], lengths


def bare_libsumo_episode(traci, config, seed: int, policy_steps: int, ego_control: bool = False) -> float:
    """The seconds of one episode of the same scenario in SUMO alone: load, add the same vehicles, step;
    nothing else (with ``ego_control``, the per-step libsumo calls that steering the ego from Python needs)."""
    files = scenario_files(config)
    ego_start = config.ego.start_position_m + config.vehicle.length_m
    rng = np.random.default_rng(seed)
    start = time.perf_counter()
    traci.load(sumo_arguments(config, files, seed, None))
    for car in plan_traffic(config, rng, EgoStart(config.ego_start_lane, ego_start, 24.0)):
        traci.vehicle.add(car.id, ROUTE_ID, typeID=TRAFFIC_TYPE, departLane=str(car.lane),
                          departPos=f"{car.position:.6f}", departSpeed=f"{car.speed:.6f}")
        traci.vehicle.setMaxSpeed(car.id, car.desired_speed)
    traci.vehicle.add(EGO_ID, ROUTE_ID, typeID=EGO_TYPE, departLane=str(config.ego_start_lane),
                      departPos=f"{ego_start:.6f}", departSpeed="24")
    traci.simulationStep()
    if ego_control:
        traci.vehicle.setSpeedMode(EGO_ID, 0)
    v = traci.vehicle
    for _ in range(policy_steps * config.simulation.steps_per_action):
        if ego_control:
            speed = v.getSpeed(EGO_ID)
            v.getLaneIndex(EGO_ID)
            v.setSpeed(EGO_ID, speed)
        traci.simulationStep()
        if ego_control:
            v.getSpeed(EGO_ID)
            traci.simulation.getCollidingVehiclesNumber()
            v.getLanePosition(EGO_ID)
    return time.perf_counter() - start


def bench_highway_env(config, seconds: float, seed: int, policy: str) -> float | None:
    try:
        import gymnasium as gym
        import highway_env  # noqa: F401  (registers highway-v0)
    except ImportError:
        return None
    env = gym.make("highway-v0", config={
        "lanes_count": config.road.lanes,
        "vehicles_count": config.traffic_vehicles,
        "duration": config.simulation.max_policy_steps,
        "simulation_frequency": round(1 / config.simulation.step_s),
        "policy_frequency": round(1 / config.simulation.policy_period_s),
        "action": {"type": "DiscreteMetaAction"},
        "observation": {"type": "Kinematics", "vehicles_count": config.observation.vehicles + 1},
    })
    rng = np.random.default_rng(seed)
    steps, episode = 0, 0
    start = time.perf_counter()
    while time.perf_counter() - start < seconds:
        env.reset(seed=seed + episode)
        episode += 1
        done = False
        while not done:
            _, _, terminated, truncated, _ = env.step(choose(policy, rng))
            steps += 1
            done = terminated or truncated
    elapsed = time.perf_counter() - start
    env.close()
    return steps / elapsed


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--config", default=None, help="env YAML (default: the paper scenario)")
    parser.add_argument("--seconds", type=float, default=10.0)
    parser.add_argument("--highway-env-seconds", type=float, default=20.0)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--policies", nargs="+", choices=["random", "idle"], default=["random", "idle"])
    args = parser.parse_args()
    config = load_config(args.config)

    for policy in args.policies:
        ours, floor, control, lengths = bench_side_by_side(config, args.seconds, args.seed, policy)
        henv = bench_highway_env(config, args.highway_env_seconds, args.seed, policy)

        print(f"policy {policy}: {len(lengths)} episodes, mean length {np.mean(lengths):.1f} policy steps")
        print(f"  HighwaySumo-v0        {ours:10.1f} policy steps/s")
        print(f"  bare libsumo (floor)  {floor:10.1f} policy steps/s   ours/floor = {ours / floor:.2f}  (target >= 0.9)")
        print(f"  floor + ego control   {control:10.1f} policy steps/s   its /floor = {control / floor:.2f}  "
              "(the most a per-step Python ego control reaches)")
        if henv is None:
            print("  highway-env           not installed (pip install -e '.[bench]')")
        else:
            print(f"  highway-env highway-v0{henv:10.1f} policy steps/s   ours/highway-env = {ours / henv:.0f}x  "
                  "(target >= 150x)")


if __name__ == "__main__":
    main()
