#!/usr/bin/env python3
"""A random agent on Reach: the smallest complete use of reach_env.

    PYTHONPATH=python python3 python/examples/random_agent.py [--server HOST:PORT]

Without --server it starts a local reach-server (from the build, $REACH_SERVER_BIN or PATH).
"""
from __future__ import annotations

import argparse
import contextlib

import gymnasium as gym
import numpy as np

import reach_env


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--server", help="reach-server HOST:PORT (default: start a local one)")
    parser.add_argument("--episodes", type=int, default=200)
    parser.add_argument("--action-space", default="A3", choices=["A1", "A2", "A3"])
    parser.add_argument("--max-tries", type=int, default=1)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()

    with contextlib.ExitStack() as stack:
        server = args.server or stack.enter_context(reach_env.LocalServer()).address
        env = gym.make(
            "ReachHollie-v0", server=server, action_space=args.action_space, max_tries=args.max_tries, threshold=0.10
        )
        stack.callback(env.close)
        env.action_space.seed(args.seed)
        obs, _ = env.reset(seed=args.seed)
        distances, successes = [], 0
        for _ in range(args.episodes):
            done = False
            while not done:
                obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
                done = terminated or truncated
            distances.append(info["distance"])
            successes += info["is_success"]
            obs, _ = env.reset()
        print(
            f"{args.episodes} random episodes ({args.action_space}, {args.max_tries} tries): "
            f"avg distance {np.mean(distances):.3f} m, success at 10 cm {successes / args.episodes:.3f}"
        )


if __name__ == "__main__":
    main()
