"""The ``highway-sumo`` command line.

Errors the user can act on (a bad config key, a missing SUMO) print one line and exit 2,
never a traceback.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from highway_sumo.errors import HighwaySumoError


def _cmd_build_net(args: argparse.Namespace) -> None:
    from highway_sumo.config import load_config
    from highway_sumo.sim.network import write_committed_files

    config = load_config(args.config)
    for path in write_committed_files(config, Path(args.out)):
        print(path)


def _cmd_episode(args: argparse.Namespace) -> None:
    from highway_sumo.experiments.episode import run_episodes

    summary = run_episodes(args.config, policy=args.policy, episodes=args.episodes, seed=args.seed,
                           fcd_output=args.fcd)
    print(summary.to_string(index=False, float_format=lambda x: f"{x:.2f}"))
    if args.json:
        Path(args.json).write_text(json.dumps(summary.to_dict(orient="records"), indent=2))


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="highway-sumo", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser("episode", help="run episodes of a fixed policy and print their summary")
    p.add_argument("--config", default=None, help="env YAML (default: the paper scenario)")
    p.add_argument("--policy", default="reference", choices=["reference", "random", "idle"])
    p.add_argument("--episodes", type=int, default=1)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--fcd", default=None, help="FCD output path; may hold {episode} and {seed}")
    p.add_argument("--json", default=None, help="also write the summary rows to this JSON file")
    p.set_defaults(func=_cmd_episode)

    p = sub.add_parser("build-net", help="regenerate sumo_net/ (sources, net, vehicle types) with netconvert")
    p.add_argument("--config", default=None, help="env YAML (default: the paper scenario)")
    p.add_argument("--out", default="sumo_net")
    p.set_defaults(func=_cmd_build_net)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        args.func(args)
    except HighwaySumoError as err:
        print(f"highway-sumo: error: {err}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
