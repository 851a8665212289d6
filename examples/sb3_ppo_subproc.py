"""Stable-Baselines3's PPO on four HighwaySumo-v0 environments in worker processes (SubprocVecEnv):
libsumo allows one simulation per process, so each worker holds one.

    pip install -e '.[sb3]'
    python examples/sb3_ppo_subproc.py --steps 20000 --envs 4
"""

import argparse

from stable_baselines3 import PPO
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.vec_env import SubprocVecEnv


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=20000)
    parser.add_argument("--envs", type=int, default=4)
    args = parser.parse_args()

    # "highway_sumo:..." makes each worker import highway_sumo, which registers the id.
    vec = make_vec_env("highway_sumo:HighwaySumo-v0", n_envs=args.envs, seed=0, vec_env_cls=SubprocVecEnv)
    n_steps = max(8, min(128, args.steps // args.envs))
    model = PPO("MlpPolicy", vec, n_steps=n_steps, batch_size=min(64, n_steps * args.envs), seed=0, verbose=0)
    model.learn(total_timesteps=args.steps)
    print(f"trained {model.num_timesteps} steps on {args.envs} worker processes")
    vec.close()


if __name__ == "__main__":
    main()
