"""Can the 1 Hz meta-action interface brake in time? A scripted meta-action policy that never
changes lane and presses SLOWER whenever the leader is close or closing in (the stopping distance
it needs at the leader's current braking), on the development samples of a scenario, with the
ddqn_critical speed grid down to 0 m/s.

    python scripts/results/braking_probe.py \\
        [--scenario decelerating_leader] [--samples 20] [--policy-period 1.0]

Reads the traffic through libsumo (it is a probe of the interface, not a driver: it knows the
leader's acceleration, which the agent's observation does not hold).
"""

from __future__ import annotations

import argparse

import libsumo

from highway_sumo.config import make_config
from highway_sumo.env.actions import MetaAction
from highway_sumo.env.scenarios import load_scenario, sample
from highway_sumo.rollout.samples import play_sample
from highway_sumo.sim.sumo_files import EGO_ID

GRID = [0.0, 5.0, 10.0, 15.0, 20.0, 25.0, 30.0, 35.0, 40.0]  # ddqn_critical's


def braking_policy(headway_s: float = 1.5):
    state: dict = {}

    def act(obs, info) -> int:
        v = libsumo.vehicle.getSpeed(EGO_ID)
        if info["time"] == 0.0:
            state["cruise"] = v
        lead = libsumo.vehicle.getLeader(EGO_ID, 250.0)
        if lead and lead[0]:
            gap, vl = lead[1], libsumo.vehicle.getSpeed(lead[0])
            al = libsumo.vehicle.getAcceleration(lead[0])
            closing = v - vl
            ttc = gap / closing if closing > 0 else float("inf")
            lead_stop = vl * vl / (2 * -al) if al < -0.5 else float("inf")
            need = v * v / (2 * max(gap - 3 + lead_stop, 0.1))  # deceleration to stop behind it
            if gap < 2 + headway_s * v or ttc < 6 or need > 2.0:
                return int(MetaAction.SLOWER)
            if v < state["cruise"] - 2 and gap > 2 + 2 * headway_s * v and closing < 0:
                return int(MetaAction.FASTER)
        elif v < state["cruise"] - 2:
            return int(MetaAction.FASTER)
        return int(MetaAction.IDLE)

    return act


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", default="decelerating_leader")
    parser.add_argument("--samples", type=int, default=20)
    parser.add_argument("--policy-period", type=float, default=1.0)
    args = parser.parse_args()
    base = make_config(None, **{"ego.target_speeds_mps": GRID, "simulation.policy_period_s": args.policy_period})
    logical = load_scenario(args.scenario)
    passed = 0
    for k in range(args.samples):
        row = play_sample(braking_policy(), sample(logical, k), base)
        passed += row["passed"]
        print(f"sample {k:2d}: {'passed' if row['passed'] else 'failed: ' + row['reasons']}")
    print(f"{args.scenario}, policy period {args.policy_period:g} s: {passed}/{args.samples} passed")


if __name__ == "__main__":
    main()
