"""Training throughput: frames per second with one gradient step per frame, side by side.

Runs, in one process and one after the other on the same machine:
  1. environment only: the collector with a random policy (no updates);
  2. updates only: DQN loss + Adam steps on a filled replay buffer (no environment);
  3. training: collector + one gradient step per frame (what `highway-sumo train` does), with
     ``training.collection`` sync (the default) and async (a collector process beside the learner),
     each eager (the default) and fast (``dqn.compile`` + ``dqn.fused_adam``; the compile's own
     seconds are included);
  4. Stable-Baselines3's DQN (`pip install -e '.[sb3]'`) on `gym.make("HighwaySumo-v0")` of the same
     scenario, in this process, with the same network (an MLP of trunk + stream units: SB3 has no
     dueling head), learning rate, buffer, warm-up, batch, gamma, gradient steps per frame and
     target-copy period, for the frames our training took;
and prints frames (or updates) per second and the ratios, plus an estimate of the paper
protocol's wall time from the measured rate.

    python scripts/bench/bench_train.py [--config configs/agent/dqn.yaml] [--frames 3000] [--episodes 150] [--rounds 1]
"""

from __future__ import annotations

import argparse
import json
import statistics
import tempfile
import time

import torch

from highway_sumo.agents.dqn import build_dqn
from highway_sumo.config import load_agent_config
from highway_sumo.agents.torchrl_env import env_spaces
from highway_sumo.training.train import make_collector, train


def bench_collector(agent, env_config, agent_config, frames: int) -> float:
    collector, env = make_collector(agent, env_config, agent_config, [0] * agent_config.training.workers)
    n, start = 0, None
    try:
        for batch in collector:
            agent.store(batch)  # what the trainer does
            if start is None:  # skip the first batch: worker start-up
                start = time.perf_counter()
                continue
            n += batch.numel()
            if n >= frames:
                break
    finally:
        collector.shutdown()
        if env is not None and not env.is_closed:
            env.close()
    return n / (time.perf_counter() - start)


def bench_updates(agent, updates: int) -> float:
    for _ in range(3):  # the first calls compile (dqn.compile)
        agent.update()
    start = time.perf_counter()
    for _ in range(updates):
        agent.update()
    return updates / (time.perf_counter() - start)


def bench_sb3(agent_config, env_config, frames: int) -> float | None:
    try:
        from stable_baselines3 import DQN
    except ImportError:
        return None
    import gymnasium as gym

    import highway_sumo

    d, net = agent_config.dqn, agent_config.network
    period = max(1, round(1 / d.updates_per_frame))  # SB3: one gradient step every train_freq frames
    env = gym.make(highway_sumo.ENV_ID, config=env_config)
    model = DQN("MlpPolicy", env, policy_kwargs={"net_arch": [*net.trunk, net.stream_units]},
                learning_rate=d.learning_rate, buffer_size=d.buffer_size, learning_starts=d.warmup_frames,
                batch_size=d.batch_size, gamma=d.gamma, train_freq=period, gradient_steps=1,
                target_update_interval=d.hard_update_period * period, exploration_fraction=0.1,
                max_grad_norm=d.grad_clip_norm or 1e9, seed=0, device="cpu")
    start = time.perf_counter()
    model.learn(total_timesteps=frames)
    elapsed = time.perf_counter() - start
    env.close()
    return frames / elapsed


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--config", default="dqn", help="agent config (a path or a shipped name; default: "
                        "%(default)s, the paper's MLP, which SB3's DQN can match)")
    parser.add_argument("--frames", type=int, default=3000)
    parser.add_argument("--episodes", type=int, default=150, help="episodes of the training measurement")
    parser.add_argument("--rounds", type=int, default=1, help="rounds of the training runs and SB3, taken in turn; "
                        "the medians are printed (more rounds on a busy machine)")
    args = parser.parse_args()
    agent_config, env_config = load_agent_config(args.config)
    torch.set_num_threads(agent_config.training.torch_threads)
    torch.manual_seed(0)
    observation_shape, action_spec = env_spaces(env_config)

    fast = {"compile": True, "fused_adam": True}
    fast_config = agent_config.model_copy(update={"dqn": agent_config.dqn.model_copy(update=fast)})
    agent = build_dqn(agent_config, observation_shape, action_spec)
    env_fps = bench_collector(agent, env_config, agent_config, args.frames)
    update_rate = bench_updates(agent, args.frames)
    fast_agent = build_dqn(fast_config, observation_shape, action_spec)
    fast_agent.replay.extend(agent.replay[:len(agent.replay)])
    fast_update_rate = bench_updates(fast_agent, args.frames)

    short = load_agent_config(args.config, **{"training.episodes": args.episodes})[0]
    runs = [("eager", "sync"), ("eager", "async"), ("fast", "sync"), ("fast", "async")]
    fps: dict[tuple[str, str], list[float]] = {run: [] for run in runs}
    sb3: list[float] = []
    frames = None
    for _ in range(args.rounds):  # each round: ours in each mode, then SB3, so a slow spell hits one round
        for speed, collection in runs:
            dqn_update = fast if speed == "fast" else {}
            config = short.model_copy(update={"training": short.training.model_copy(update={"collection": collection}),
                                              "dqn": short.dqn.model_copy(update=dqn_update)})
            with tempfile.TemporaryDirectory() as tmp:
                run = train(config, env_config, tmp, progress=False)
                summary = json.loads(run.summary.read_text())
            fps[speed, collection].append(summary["frames_per_s"])
            frames = frames or summary["frames"]
        sb3_fps = bench_sb3(agent_config, env_config, frames)
        if sb3_fps is not None:
            sb3.append(sb3_fps)
    median = statistics.median
    train_fps = median(fps["eager", "sync"])

    print(f"config: {args.config} ({agent_config.name}), workers {agent_config.training.workers}, "
          f"batch {agent_config.dqn.batch_size}, {args.rounds} round(s): medians")
    print(f"environment only (collector, random policy) {env_fps:8.0f} frames/s")
    print(f"updates only (DQN loss + Adam)              {update_rate:8.0f} updates/s")
    print(f"updates only, compiled loss + fused Adam    {fast_update_rate:8.0f} updates/s  "
          f"(= {fast_update_rate / update_rate:.2f} x eager)")
    for (speed, collection), values in fps.items():
        value = median(values)
        print(f"training, {collection:5s} {speed:5s} ({frames} frames)    {value:8.0f} frames/s  "
              f"(= {value / train_fps:.2f} x sync eager, {value / env_fps:.2f} x env only)")
    if not sb3:
        print("Stable-Baselines3 DQN: not installed (pip install -e '.[sb3]')")
    else:
        print(f"Stable-Baselines3 DQN, same settings        {median(sb3):8.0f} frames/s")
        # each round's own ratio, then their median: a round shares its machine's state
        print("ours / SB3 (targets: sync 1.0x, async 1.35x): " + ", ".join(
            f"{c} {s} {median([v / b for v, b in zip(values, sb3)]):.2f}x" for (s, c), values in fps.items()))
    print("paper protocol (2000 episodes) takes about frames / this rate; the full run's train_summary.json "
          "has the measured wall time")


if __name__ == "__main__":
    main()
