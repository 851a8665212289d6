"""sb3-contrib's MaskablePPO: it asks the env for action_masks(), so the five meta-actions that
would do nothing now (a lane change off the road or during a lane change, FASTER at the top of the
speed grid) are never chosen.

    pip install -e '.[sb3]'
    python examples/maskable_ppo.py --steps 20000
"""

import argparse

import gymnasium as gym
from sb3_contrib import MaskablePPO

import highway_sumo  # noqa: F401  (registers HighwaySumo-v0)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=20000)
    args = parser.parse_args()

    env = gym.make("HighwaySumo-v0")
    n_steps = max(16, min(256, args.steps))
    model = MaskablePPO("MlpPolicy", env, n_steps=n_steps, batch_size=min(64, n_steps), seed=0, verbose=0)
    model.learn(total_timesteps=args.steps)
    obs, _ = env.reset(seed=1_000_000_000)
    masks = env.unwrapped.action_masks()
    action, _ = model.predict(obs, action_masks=masks, deterministic=True)
    print(f"trained {model.num_timesteps} steps; meaningful actions now {masks.astype(int).tolist()}, "
          f"chosen {int(action)}")
    env.close()


if __name__ == "__main__":
    main()
