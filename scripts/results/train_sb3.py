"""A Stable-Baselines3 method trained on a benchmark task, with an agent config's observation, controller and
reward (as ``highway-sumo train --task`` gives its own): the SB3 rows of docs/results/learned/.

    python scripts/results/train_sb3.py --task merge_from_ramp --algorithm MaskablePPO --steps 60000 --seed 0 \
        --agent docs/results/networks/ddqn_best_merge_from_ramp.yaml --out runs/learned/maskable_ppo_merge_seed0.zip

The episodes are seeded by the training-seed rules of seeds.py (seed S: S * 1e6, S * 1e6 + 1, ...), disjoint
from every task's development and confirmatory seeds. MaskablePPO reads the env's action mask. The model is
saved at the end (and every ``--checkpoint-steps``) as ``--out``, beside the env config it trained in
(``NAME.env.yaml``: its observation, controller and reward), which ``highway-sumo evaluate --task TASK --policy
OUT`` and ``scripts/results/learned_rows.py`` drive; ``NAME.json`` records the command, the steps and the wall
time.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import yaml

from highway_sumo.agents.sb3_policy import sb3_env_file
from highway_sumo.agents.torchrl_env import SeededEpisodes
from highway_sumo.config.agent import load_agent_config
from highway_sumo.config.task import load_task, task_training_env
from highway_sumo.env.highway_env import HighwaySumoEnv
from highway_sumo.files import atomic_write_text
from highway_sumo.seeds import training_seed

ALGORITHMS = {"MaskablePPO": "sb3_contrib", "QRDQN": "sb3_contrib", "DQN": "stable_baselines3",
              "PPO": "stable_baselines3"}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--task", required=True)
    parser.add_argument("--algorithm", choices=sorted(ALGORITHMS), required=True)
    parser.add_argument("--agent", required=True, help="an agent config (a file or a shipped name): its observation, "
                        "controller and reward")
    parser.add_argument("--steps", type=int, required=True, help="environment steps (the budget)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--checkpoint-steps", type=int, default=10_000)
    parser.add_argument("--out", required=True, help="the model's .zip")
    parser.add_argument("--torch-threads", type=int, default=1, help="torch's threads (default 1: a small network "
                        "gains nothing from more, and on a shared machine more threads spin against each other)")
    args = parser.parse_args()
    import importlib

    import torch

    torch.set_num_threads(args.torch_threads)

    from stable_baselines3.common.callbacks import CheckpointCallback

    algorithm = getattr(importlib.import_module(ALGORITHMS[args.algorithm]), args.algorithm)
    _, agent_env = load_agent_config(args.agent)
    config = task_training_env(load_task(args.task), agent_env)
    env = SeededEpisodes(HighwaySumoEnv(config), training_seed(args.seed, 0, 1, 0), 1)
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    model = algorithm("MlpPolicy", env, seed=args.seed, verbose=0, device="cpu")
    checkpoints = CheckpointCallback(args.checkpoint_steps, str(out.with_suffix("")) + "_checkpoints",
                                     name_prefix=out.stem)
    t0 = time.perf_counter()
    try:
        model.learn(total_timesteps=args.steps, callback=checkpoints, progress_bar=False)
    finally:
        env.close()
    model.save(out)
    atomic_write_text(sb3_env_file(out), yaml.safe_dump(config.model_dump(mode="json"), sort_keys=False))
    atomic_write_text(out.with_suffix(".json"), json.dumps(
        {"command": " ".join(sys.argv), "algorithm": args.algorithm, "steps": int(model.num_timesteps),
         "seed": args.seed, "task": args.task, "agent": args.agent, "torch_threads": args.torch_threads,
         "wall_time_s": time.perf_counter() - t0}, indent=2) + "\n")
    print(f"{args.algorithm} trained {model.num_timesteps} steps on {args.task} into {out} "
          f"({(time.perf_counter() - t0) / 60:.1f} min)")


if __name__ == "__main__":
    main()
