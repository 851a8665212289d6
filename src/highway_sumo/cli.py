"""The ``highway-sumo`` command line.

Errors the user can act on (a bad config key, a missing SUMO) print one line and exit 2,
never a traceback.
"""

from __future__ import annotations

import argparse
import difflib
import json
import logging
import os
import sys
from pathlib import Path

from highway_sumo import __version__
from highway_sumo.errors import ArgumentError, HighwaySumoError
from highway_sumo.interrupts import Terminated, handled_signals


def _cmd_build_net(args: argparse.Namespace) -> None:
    from highway_sumo.config import load_config
    from highway_sumo.sim.sumo_files import write_committed_files

    config = load_config(args.config)
    for path in write_committed_files(config, Path(args.out)):
        print(path)


def _cmd_episode(args: argparse.Namespace) -> None:
    from highway_sumo.evaluation.fixed_episodes import run_episodes
    from highway_sumo.files import atomic_write_text, ensure_writable

    if args.json:  # a folder that cannot take the file: now, not after the episodes
        ensure_writable(Path(args.json).parent)
    summary = run_episodes(args.config, policy=args.policy, episodes=args.episodes, seed=args.seed,
                           fcd_output=args.fcd)
    print(summary.to_string(index=False, float_format=lambda x: f"{x:.2f}"))
    if args.json:
        atomic_write_text(Path(args.json), json.dumps(summary.to_dict(orient="records"), indent=2))


def _quiet_torchrl() -> None:
    """torchrl logs coloured INFO lines to stdout (buffer creation...), which break the progress bars:
    warnings only, here and in every worker process (torchrl reads RL_LOGGING_LEVEL at import), unless
    the user set the variable."""
    os.environ.setdefault("RL_LOGGING_LEVEL", "WARNING")
    logging.getLogger("torchrl").setLevel(os.environ["RL_LOGGING_LEVEL"])


def _cmd_train(args: argparse.Namespace) -> None:
    from highway_sumo.config import load_agent_config

    overrides = {}
    if args.episodes is not None:
        overrides["training.episodes"] = args.episodes
    if args.seed is not None:
        overrides["training.seed"] = args.seed
    if args.device is not None:
        overrides["training.device"] = args.device
    agent, env = load_agent_config(args.config, **overrides)
    task = ""
    if args.task:  # the task's road, traffic and episode length; the agent's observation, controller and reward
        from highway_sumo.config.task import load_task, task_training_env

        loaded = load_task(args.task)
        env, task = task_training_env(loaded, env), f"_{loaded.name}"
    from highway_sumo.training.train import train  # after the config: a bad one fails before ~8 s of torch import

    out = args.out or f"runs/{agent.name}{task}_seed{agent.training.seed}"

    def started() -> None:  # once the run folder is checked: a refused start says only why
        print(f"training {agent.name} (seed {agent.training.seed}, {agent.training.episodes} episodes) into {out}",
              flush=True)

    run = train(agent, env, out, resume=args.resume, progress=not args.no_progress, overwrite=args.overwrite,
                started=started)
    print(Path(run.summary).read_text())
    if args.task:
        print(f"run folder: {run.root}\nnext: highway-sumo evaluate --task {args.task} --policy {run.root}   (the task's "
              f"development seeds, judged), then highway-sumo benchmark --tasks {args.task} --policy {run.root}")
    elif env.road.network == "straight":
        print(f"run folder: {run.root}\nnext: highway-sumo evaluate --policy {run.root}   (held-out test seeds), then "
              f"highway-sumo scenarios --policy {run.root}   (the critical scenarios)")
    else:  # the critical scenarios are scripted on the straight road
        print(f"run folder: {run.root}\nnext: highway-sumo evaluate --policy {run.root} --fcd {run.root}/fcd   "
              f"(held-out test seeds on its {env.road.network} road), then highway-sumo replay on one of the FCDs")


def _settings(pairs: list[str]) -> dict:
    """``KEY=VALUE`` pairs as dotted overrides, each VALUE read as YAML (numbers, lists, null...)."""
    from highway_sumo.config import parse_yaml
    from highway_sumo.errors import ConfigError

    out = {}
    for pair in pairs:
        key, sep, value = pair.partition("=")
        if not sep or not key:
            raise ConfigError(f"--set {pair!r}: expected KEY=VALUE, e.g. traffic.density=1.5")
        if key in out:
            raise ConfigError(f"--set {key} is given twice")
        out[key] = parse_yaml(value, f"--set {pair!r}")
    return out


def _cmd_evaluate(args: argparse.Namespace) -> None:
    from highway_sumo.evaluation.evaluate import evaluate

    summary, out = evaluate(args.policy, episodes=args.episodes, seeds=args.seeds, fcd_dir=args.fcd,
                            out_dir=args.out, env_config=args.config, env_overrides=_settings(args.set),
                            progress=not args.no_progress, model=args.model, confirmatory=args.confirmatory,
                            ledger=args.ledger, workers=args.workers, task=args.task)
    print(summary.to_string(index=False, float_format=lambda x: f"{x:.3f}"))
    if (out / "evaluation.json").exists() and json.loads((out / "evaluation.json").read_text()).get("road") == "ring":
        print("the ring road: return is eq. (27) as the paper writes it (negative every step), normalised_return its "
              "[0, 1] per step form; the traffic's flow and stop-and-go come from its FCD: --fcd DIR, then "
              "highway-sumo replay DIR/fcd_SEED.xml")
    print("ci95: 95 % interval of the mean (Wilson for a rate, else a bootstrap over seeds, then episodes); "
          "t_low/t_high: Student-t over the episodes pooled (cut at 0 for quantities that cannot be negative); "
          "n: episodes; seeds: training seeds pooled; per_seed: each seed's mean")
    if args.confirmatory:
        print(f"recorded in {args.ledger}")
    print(f"tables in {out}")


def _cmd_scorecard(args: argparse.Namespace) -> None:
    from highway_sumo.evaluation.scorecard import scorecard

    out = scorecard(args.policy, episodes=args.episodes, samples=args.samples, out_dir=args.out,
                    baselines_dir=args.baselines, families=args.family, progress=not args.no_progress,
                    workers=args.workers)
    print((out / "scorecard.md").read_text())
    print(f"scorecard in {out / 'scorecard.md'} and {out / 'scorecard.png'}")


def _cmd_benchmark(args: argparse.Namespace) -> None:
    from highway_sumo.analysis.benchmark import benchmark, task_list

    if args.list:
        print(task_list())
        return
    if args.policy is None:
        raise ArgumentError("policy", None, "benchmark a driver (a run folder, a fixed policy or an SB3 model), or "
                            "--list the tasks")
    out = benchmark(args.policy, tasks=args.tasks, episodes=args.episodes, seeds=args.seeds, workers=args.workers,
                    out_dir=args.out, baselines_dir=args.baselines, progress=not args.no_progress,
                    ray_address=args.ray)
    print((out / "leaderboard.md").read_text())
    print(f"benchmark in {out / 'benchmark.csv'}, {out / 'leaderboard.md'} and {out / 'benchmark.png'}")


def _cmd_select(args: argparse.Namespace) -> None:
    from highway_sumo.training.run_files import RunFolder
    from highway_sumo.training.selection import select_model

    run = RunFolder(args.run)
    run.read_config()  # not a run folder: said now, before a lock file is left in it
    with run.lock("selecting a model"):  # never beside a train (or another select) writing the same folder
        selection = select_model(run, episodes=args.episodes, collision_rate_limit=args.collision_rate_limit,
                                 ensemble=args.ensemble, check_episodes=args.check_episodes,
                                 scenario_samples=args.scenario_samples,
                                 scenarios=tuple(args.scenario) if args.scenario else None, workers=args.workers,
                                 stop_hopeless=False if args.score_all else None, progress=not args.no_progress)
    print(selection.scores.to_string(index=False, float_format=lambda x: f"{x:.3f}"))
    networks = ", ".join(str(e) for e in selection.episodes)
    what = f"the network of episode {networks}" if len(selection.episodes) == 1 else \
        f"the mean Q-values of the networks of episodes {networks}"
    print(f"model.pt: {what}; the last one in {run.last_model.name}; scores in {run.validation}")
    if selection.check:
        c = selection.check
        print(f"model.pt on {c['validation_episodes']} further validation episodes: {c['collisions']} collisions, "
              f"{c['distance']:.0f} m, normalised return {c['normalised_return']:.2f} ({run.model_validation})")


def _cmd_replay(args: argparse.Namespace) -> None:
    from highway_sumo.analysis.replay import replay

    metrics, out = replay(args.fcd, args.out, actions=args.actions, seed=args.seed, animate=not args.no_animation,
                          progress=True, net=args.net, from_s=args.from_s)
    ring = metrics.pop("ring", {})  # a ring road's traffic measures
    for key, value in [*metrics.items(), *((f"ring {k}", v) for k, v in ring.items())]:
        print(f"{key:>28}: {value:.3f}" if isinstance(value, float) else f"{key:>28}: {value}")
    print(f"metrics, pictures and animation in {out}")


def _cmd_scenarios(args: argparse.Namespace) -> None:
    import pandas as pd

    from highway_sumo.env.scenarios import scenario_names
    from highway_sumo.evaluation.scenarios import run_scenarios

    if args.list:
        from highway_sumo.env.scenarios import load_scenario

        for name in scenario_names():
            scenario = load_scenario(name)
            print(f"{name:<20} {scenario.family:<20} {scenario.duration_s:>4.0f} s  {scenario.description}")
        return
    families, _ = run_scenarios(args.policy or ["reference"], args.family, samples=args.samples, out_dir=args.out,
                                progress=not args.no_progress, first_sample=args.first_sample,
                                confirmatory=args.confirmatory, ledger=args.ledger, workers=args.workers,
                                task=args.task)
    shown = families[["policy", "scenario", "samples", "passed", "pass_rate", "pass_ci95_low", "pass_ci95_high",
                      "collisions", "ego_fault_collisions", "unavoidable_collisions", "mean_progress_ratio",
                      "lane_changes_per_min"]]
    with pd.option_context("display.width", 200, "display.max_columns", 20):
        print(shown.to_string(index=False, float_format=lambda x: f"{x:.2f}"))
    print(f"tables in {args.out} (families.csv, samples.csv); failed samples' FCD in {Path(args.out) / 'fcd'}")


def _cmd_experiment(args: argparse.Namespace) -> None:
    from highway_sumo.config import experiment_with_seeds, load_experiment_config, updated_experiment
    from highway_sumo.study.study import run_experiment

    experiment, methods = load_experiment_config(args.config)
    if args.seeds:
        experiment = experiment_with_seeds(experiment, args.seeds)
    if args.jobs is not None:
        experiment = updated_experiment(experiment, "--jobs", parallel_jobs=args.jobs)
    out = args.out or f"runs/experiment_{experiment.name}{'_quick' if args.quick else ''}"
    report = run_experiment(experiment, methods, out, quick=args.quick, ray_address=args.ray)
    print(f"report: {report}")


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="highway-sumo", description=__doc__.splitlines()[0].replace("``", ""))
    parser.add_argument("--version", action="version", version=f"%(prog)s {__version__}")
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser("train", help="train DQN or dueling DQN headless")
    p.add_argument("--config", default="ddqn", help="agent YAML, or the name of a shipped one: dqn, ddqn, "
                   "ddqn_best, ... (default: %(default)s)")
    p.add_argument("--episodes", type=int, default=None, help="override training.episodes")
    p.add_argument("--seed", type=int, default=None, help="override training.seed")
    p.add_argument("--device", default=None, help="override training.device: cpu, cuda, cuda:N, auto (a GPU "
                   "when present)")
    p.add_argument("--task", default=None, help="train on a benchmark task's road, traffic and episode length (see "
                   "benchmark --list), with the agent's own observation, controller and reward; then evaluate --task")
    p.add_argument("--out", default=None, help="run folder (default: runs/NAME_seedS, or runs/NAME_TASK_seedS)")
    p.add_argument("--resume", action="store_true", help="continue the run in --out from its last checkpoint")
    p.add_argument("--overwrite", action="store_true", help="start again in an --out that holds a run (its files "
                   "are replaced)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(func=_cmd_train)

    p = sub.add_parser("evaluate", help="greedy evaluation of a run (or the reference model) on held-out seeds")
    p.add_argument("--policy", required=True, help="a run folder, or a fixed policy: the baselines reference, "
                   "tuned_reference, competent, lookahead, frontier (with --task: the task's own tuned_reference and "
                   "planner), the degenerate idle, random, brake, crawl, the blind "
                   "controls timer, idle_layer, timer_layer (the last two on the safety layer), or the ring road's "
                   "human and follower_stopper; or a Stable-Baselines3 model's .zip (MaskablePPO, QRDQN, DQN, "
                   "PPO, ...)")
    p.add_argument("--episodes", type=int, default=None, help="default: evaluation.episodes of the run (50)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument("--seeds", type=int, nargs="+", default=None, help="explicit test seeds (>= 1e9)")
    p.add_argument("--fcd", default=None, help="write FCD per episode into this folder")
    p.add_argument("--out", default=None, help="output folder (default: RUN/evaluation; with --config or --set "
                   "RUN/evaluation_CONFIG, so that another road or traffic never replaces its tables)")
    p.add_argument("--config", default=None, help="env YAML: the road and traffic (default: the run's own, or "
                   "the paper's for the reference); a run keeps its observation and speed grid")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="override an env key, e.g. --set traffic.density=1.5 (repeatable)")
    p.add_argument("--task", default=None, help="a benchmark task (see benchmark --list) or a task file: its road, "
                   "traffic, development seeds (confirmatory ones with --confirmatory) and judge; episodes.csv then "
                   "carries progress, passed and reasons, and tuned_reference and frontier drive with the task's own "
                   "parameters")
    p.add_argument("--model", default=None, help="the run's network file (default model.pt; model_last.pt: the "
                   "last network of a run whose model.pt was selected on validation seeds)")
    p.add_argument("--confirmatory", action="store_true", help="evaluate on the confirmatory seeds (1.25e9 + k), "
                   "kept for a frozen configuration, and record it in --ledger")
    p.add_argument("--workers", type=int, default=1, help="processes driving the episodes, each with its own "
                   "SUMO; the same tables with any number (default: 1)")
    p.add_argument("--ledger", default="docs/results/confirmatory_ledger.csv", help="the ledger of confirmatory "
                   "evaluations (default: %(default)s)")
    p.set_defaults(func=_cmd_evaluate)

    p = sub.add_parser("scorecard", help="one page and one picture for any driver: random traffic, every critical "
                       "family, and the driver against the baselines (reference, tuned_reference, competent, "
                       "lookahead)",
                       description="One page (scorecard.md) and one picture (scorecard.png) for any driver: its random "
                       "traffic on the paper road, every critical family under the calibrated judge, and the driver "
                       "against the baselines reference, tuned_reference, competent and lookahead on the same seeds "
                       "and samples. The baselines are computed once and kept in --baselines for the next scorecard "
                       "of the same seeds, families and code (at the defaults that first run takes tens of minutes, "
                       "mostly the look-ahead planner; --episodes 2 --samples 1 about two).")
    p.add_argument("--policy", required=True, help="a run folder, a fixed policy or an SB3 model's .zip (see evaluate)")
    p.add_argument("--episodes", type=int, default=50, help="random-traffic episodes, the development test seeds "
                   "from 1e9 (default: %(default)s)")
    p.add_argument("--samples", type=int, default=20, help="development samples of every family (default: %(default)s)")
    p.add_argument("--family", action="append", default=None, help="only these critical scenarios (repeatable; "
                   "default: every shipped one)")
    p.add_argument("--out", default=None, help="output folder (default: runs/scorecard_NAME)")
    p.add_argument("--baselines", default="runs/scorecard_baselines", help="where the baselines' results are kept "
                   "and reused by the next scorecard of the same size (default: %(default)s)")
    p.add_argument("--workers", type=int, default=1, help="processes driving the episodes and samples, each with its "
                   "own SUMO; the same tables with any number (default: 1)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(func=_cmd_scorecard)

    p = sub.add_parser("benchmark", help="a driver on every task where decisions matter, judged and paired with "
                       "each task's reference, tuned_reference and frontier estimate",
                       description="A driver on every benchmark task (--list names them): each task's development "
                       "seeds, every episode judged by the random-traffic judge, paired on the same seeds with the "
                       "task's reference, tuned_reference and frontier estimate (the frontier planner searches, "
                       "privileged and slow: at the defaults the first benchmark computes the baselines for tens of "
                       "minutes and keeps them in --baselines; --episodes 3 takes a few).")
    p.add_argument("--list", action="store_true", help="list the tasks and stop")
    p.add_argument("--policy", default=None, help="a run folder, a fixed policy or an SB3 model's .zip (see evaluate)")
    p.add_argument("--tasks", nargs="+", default=None, help="shipped task names or task files (default: every "
                   "shipped task)")
    p.add_argument("--episodes", type=int, default=None, help="the first N development seeds of each task "
                   "(default: the task's development count, 50)")
    p.add_argument("--seeds", type=int, nargs="+", default=None, help="explicit development seeds instead")
    p.add_argument("--workers", type=int, default=1, help="processes driving the episodes; the same tables with any "
                   "number (default: 1)")
    p.add_argument("--out", default=None, help="output folder (default: runs/benchmark_NAME)")
    p.add_argument("--baselines", default="runs/benchmark_baselines", help="where the baselines' episodes are kept, "
                   "keyed by each task's contents, the seeds and the code (default: %(default)s)")
    p.add_argument("--ray", default=None, metavar="ADDRESS", help="every task at once, each chunk of episodes a Ray "
                   "task on the cluster at ADDRESS ('auto', or 'local' to start one of --workers CPUs here); the same "
                   "tables")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(func=_cmd_benchmark)

    p = sub.add_parser("select", help="choose a run's model.pt among its candidate networks on validation seeds")
    p.add_argument("run", help="a run folder trained with training.validation.episodes > 0")
    p.add_argument("--episodes", type=int, default=None, help="validation episodes per candidate "
                   "(default: training.validation.episodes of the run)")
    p.add_argument("--collision-rate-limit", type=float, default=None, help="candidates colliding in at most this "
                   "share of the episodes compete on return (default: training.validation.collision_rate_limit)")
    p.add_argument("--ensemble", type=int, default=None, help="model.pt averages the Q-values of this many of the "
                   "best candidates (default: training.validation.ensemble)")
    p.add_argument("--check-episodes", type=int, default=None, help="then drive model.pt on this many further "
                   "validation seeds (default: training.validation.check_episodes)")
    p.add_argument("--scenario-samples", type=int, default=None, help="critical-scenario samples per scenario of "
                   "training.validation.scenarios each candidate drives (default: training.validation.scenario_samples)")
    p.add_argument("--scenario", action="append", default=None, help="a critical scenario the candidates drive "
                   "(repeatable; default: training.validation.scenarios)")
    p.add_argument("--workers", type=int, default=None, help="processes scoring candidates side by side, the same "
                   "scores for any number (default: training.validation.workers)")
    p.add_argument("--score-all", action="store_true", help="score every candidate in full, also those that can no "
                   "longer be chosen (training.validation.stop_hopeless stops them; model.pt is the same)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(func=_cmd_select)

    p = sub.add_parser("replay", help="metrics, a space-time picture and an animation from an FCD file")
    p.add_argument("fcd", help="SUMO FCD output (.xml, .csv or .parquet)")
    p.add_argument("--out", default=None, help="output folder (default: replay/STEM/ beside the FCD file)")
    p.add_argument("--net", default=None, help="a network's net file, for a network's FCD that does not name it "
                   "(CSV or Parquet)")
    p.add_argument("--actions", default=None, help="actions.csv of 'evaluate', to show the meta-actions")
    p.add_argument("--seed", type=int, default=None, help="with --actions: the episode's seed")
    p.add_argument("--no-animation", action="store_true")
    p.add_argument("--from-s", type=float, default=None, help="a ring road's: its traffic measures from this time on "
                   "(default: the shipped ring's traffic.warmup_s, 400 s, when the ego's driver took over)")
    p.set_defaults(func=_cmd_replay)

    p = sub.add_parser("scenarios", help="drive policies through the critical scenarios and judge every sample")
    p.add_argument("--policy", action="append", default=None, help="a run folder, or a fixed policy: reference, "
                   "tuned_reference, competent, lookahead, or the degenerate idle, random, brake, crawl (repeatable; "
                   "default: reference)")
    p.add_argument("--family", action="append", default=None, help="a shipped scenario (see --list) or a scenario "
                   "YAML (repeatable; default: every shipped one)")
    p.add_argument("--samples", type=int, default=20, help="samples per scenario (default: %(default)s)")
    p.add_argument("--first-sample", type=int, default=0, help="index of the first sample (default: 0)")
    p.add_argument("--out", default="runs/scenarios", help="output folder (default: %(default)s)")
    p.add_argument("--list", action="store_true", help="list the shipped scenarios and stop")
    p.add_argument("--task", default=None, help="a benchmark task of the straight road (paper, overtaking): "
                   "tuned_reference and frontier drive with its own parameters, and every family is judged on its "
                   "R157 following-distance bar too")
    p.add_argument("--confirmatory", action="store_true", help="the confirmatory samples (kept for a frozen "
                   "configuration), each policy's run recorded in --ledger")
    p.add_argument("--ledger", default="docs/results/confirmatory_ledger.csv", help="the ledger of confirmatory "
                   "runs (default: %(default)s)")
    p.add_argument("--workers", type=int, default=1, help="processes playing the samples, each with its own SUMO; "
                   "the same tables with any number (default: 1)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(func=_cmd_scenarios)

    p = sub.add_parser("experiment", help="the study end to end: train, evaluate, figures, Table I, report")
    p.add_argument("config", help="experiment YAML, or a shipped name: paper, best")
    p.add_argument("--quick", action="store_true", help="the same pipeline in a few minutes")
    p.add_argument("--out", default=None, help="output folder (default: runs/experiment_NAME)")
    p.add_argument("--ray", default=None, metavar="ADDRESS",
                   help="run the jobs on a Ray cluster: an address, 'auto', or 'local' to start one here")
    p.add_argument("--seeds", type=int, nargs="+", default=None,
                   help="training seeds to run instead of the config's (e.g. --seeds 0 for a first look)")
    p.add_argument("--jobs", type=int, default=None, help="independent runs at once (default: parallel_jobs)")
    p.set_defaults(func=_cmd_experiment)

    p = sub.add_parser("episode", help="run episodes of a fixed policy and print their summary")
    p.add_argument("--config", default=None, help="env YAML (default: the paper's road and traffic)")
    p.add_argument("--policy", default="reference", choices=["reference", "tuned_reference", "competent", "random", "idle", "brake",
                                                            "crawl", "timer", "idle_layer", "timer_layer", "human",
                                                            "follower_stopper"],
                   help="a fixed policy; human and follower_stopper: the ring road's drivers (--config ring)")
    p.add_argument("--episodes", type=int, default=1)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--fcd", default=None, help="FCD output path; may hold {episode} and {seed}")
    p.add_argument("--json", default=None, help="also write the summary rows to this JSON file")
    p.set_defaults(func=_cmd_episode)

    p = sub.add_parser("build-net", help="regenerate sumo_net/ (sources, net, vehicle types) with netconvert")
    p.add_argument("--config", default=None, help="env YAML (default: the paper's road and traffic)")
    p.add_argument("--out", default="sumo_net")
    p.set_defaults(func=_cmd_build_net)
    return parser


class _StderrNow(logging.Handler):
    """The package's warnings as one line on the stderr of the moment (pytest's capture included)."""

    def emit(self, record: logging.LogRecord) -> None:
        print(f"highway-sumo: warning: {record.getMessage()}", file=sys.stderr)


def _show_warnings() -> None:
    package = logging.getLogger("highway_sumo")
    if not any(isinstance(h, _StderrNow) for h in package.handlers):
        package.addHandler(_StderrNow(logging.WARNING))
        package.propagate = False


def _parse(parser: argparse.ArgumentParser, argv: list[str] | None) -> argparse.Namespace:
    """The arguments; a flag the subcommand does not know is its error, with its usage and the nearest flag
    (argparse's own names the top-level usage and suggests nothing)."""
    args, unknown = parser.parse_known_args(argv)
    if unknown:
        sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction)).choices[args.command]
        flags = [flag for action in sub._actions for flag in action.option_strings]
        hints = []
        for word in unknown:
            flag = word.split("=", 1)[0]
            close = difflib.get_close_matches(flag, flags, n=1, cutoff=0.6) if word.startswith("-") else []
            if close:
                hints.append(f"{flag}: did you mean {close[0]}?")
        sub.error(f"unrecognized arguments: {' '.join(unknown)}" + (f" ({'; '.join(hints)})" if hints else ""))
    return args


def main(argv: list[str] | None = None) -> int:
    args = _parse(build_parser(), argv)
    _quiet_torchrl()
    _show_warnings()
    try:
        with handled_signals():
            args.func(args)
    except HighwaySumoError as err:  # an argument's error names the flag that gave it
        print(f"highway-sumo: error: {err.as_flag() if isinstance(err, ArgumentError) else err}", file=sys.stderr)
        return 2
    except (KeyboardInterrupt, Terminated) as err:
        what = "interrupted" if isinstance(err, KeyboardInterrupt) else "terminated"
        if hasattr(err, "last_checkpoint"):  # a training run: what the kill costs
            print(f"highway-sumo: {what} at episode {err.episodes_done}: every file written so far is whole; "
                  f"--resume continues from the last checkpoint, episode {err.last_checkpoint} (the episodes after "
                  "it are played again)", file=sys.stderr)
        else:
            print(f"highway-sumo: {what}: every file written so far is whole; a training run continues from its "
                  "last checkpoint with --resume", file=sys.stderr)
        return 130 if isinstance(err, KeyboardInterrupt) else 143
    return 0


if __name__ == "__main__":
    sys.exit(main())
