"""Stable-Baselines3's DQN on HighwaySumo-v0, as a highway-env user would write it.

    pip install -e '.[sb3]'
    python examples/sb3_dqn.py --steps 20000
"""

import argparse

import gymnasium as gym
from stable_baselines3 import DQN

import highway_sumo  # noqa: F401  (registers HighwaySumo-v0)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=20000)
    parser.add_argument("--out", default="runs/sb3_dqn")
    args = parser.parse_args()

    env = gym.make("HighwaySumo-v0")
    model = DQN("MlpPolicy", env, policy_kwargs={"net_arch": [256, 256]}, learning_rate=5e-4, buffer_size=15000,
                learning_starts=min(200, args.steps // 2), batch_size=32, gamma=0.8, train_freq=1,
                gradient_steps=1, target_update_interval=50, verbose=0, seed=0)
    model.learn(total_timesteps=args.steps)
    model.save(f"{args.out}/model")

    obs, info = env.reset(seed=1_000_000_000)  # a held-out test seed
    done, ret = False, 0.0
    while not done:
        action, _ = model.predict(obs, deterministic=True)
        obs, reward, terminated, truncated, info = env.step(int(action))
        ret += reward
        done = terminated or truncated
    print(f"test episode: return {ret:.1f}, distance {info['distance']:.0f} m, collision {info['collision']}")
    env.close()


if __name__ == "__main__":
    main()
