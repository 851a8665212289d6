"""Gymnasium's RecordVideo on render_mode="rgb_array": an MP4 of each episode of a policy (here
the IDM + MOBIL reference model driving the ego).

    pip install -e '.[video]'
    python examples/record_video.py --episodes 1 --out runs/videos
"""

import argparse

import gymnasium as gym

import highway_sumo  # noqa: F401  (registers HighwaySumo-v0)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=1)
    parser.add_argument("--seconds", type=float, default=100.0, help="episode length")
    parser.add_argument("--out", default="runs/videos")
    args = parser.parse_args()

    env = gym.make("HighwaySumo-v0", render_mode="rgb_array", ego={"driver": "reference"},
                   simulation={"episode_s": args.seconds})
    env = gym.wrappers.RecordVideo(env, args.out, episode_trigger=lambda k: True, disable_logger=True)
    for k in range(args.episodes):
        env.reset(seed=1_000_000_000 + k)
        done = False
        while not done:
            _, _, terminated, truncated, info = env.step(1)  # ignored: the reference drives
            done = terminated or truncated
        print(f"episode {k + 1}: {info['distance']:.0f} m, collision {info['collision']}")
    env.close()
    print(f"videos in {args.out}")


if __name__ == "__main__":
    main()
