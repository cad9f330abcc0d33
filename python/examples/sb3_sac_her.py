#!/usr/bin/env python3
"""Stable-Baselines3 SAC + HER on Reach with the paper's best row's settings.

All six joints (A3), sparse reward, fixed entropy coefficient 0.007, learning rate 3e-4,
batch 64, 256 x 256 networks, HER (future, 4 relabels), 18000 one-step episodes and the SB3
runs' curriculum (15 successes in a row lower the threshold, 0.20 m down to 0.02 m). The
episodes are collected from 16 sessions in one BatchStep call per step, with 24 gradient
steps per call: 1.5 updates per episode (the single-session reference run made one, which
gives 0.034 m here; two give 0.023 m but need more than 193 s; docs/python.md).
Then evaluated on reach-agent eval's 500 held-out targets (deterministic actions), the
targets of the README's results table.

    PYTHONPATH=python python3 python/examples/sb3_sac_her.py --seed 0 --out runs/sb3/seed0.json
"""
from __future__ import annotations

import argparse
import contextlib
import json
import os
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np
import torch
from stable_baselines3.common.callbacks import BaseCallback

import reach_env
from reach_env.evaluation import DEFAULT_EVAL_SEED, evaluate
from reach_env.sb3 import PAPER_BEST_ROW, ReachSb3VecEnv, sac_her


class Progress(BaseCallback):
    """Prints the episodes, the curriculum's threshold and the recent success rate now and then."""

    def __init__(self, env: ReachSb3VecEnv, every_s: float = 10.0) -> None:
        super().__init__()
        self.reach, self.every_s, self.last = env, every_s, time.monotonic()
        self.successes: list[bool] = []

    def _on_step(self) -> bool:
        self.successes += [bool(i["is_success"]) for i in self.locals["infos"]]
        if time.monotonic() - self.last >= self.every_s:
            self.last = time.monotonic()
            recent = np.mean(self.successes[-500:])
            print(f"  {self.num_timesteps} episodes, threshold {self.reach.env.threshold:.2f} m, success {recent:.2f}")
        return True


def write_atomically(path: Path, text: str) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.tmp.")
    with os.fdopen(fd, "w") as f:
        f.write(text)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)


def train(args: argparse.Namespace, server: str) -> dict[str, Any]:
    curriculum = reach_env.ThresholdSchedule(start=0.20, floor=0.02, streak=15)
    env = ReachSb3VecEnv(
        num_envs=args.num_envs, server=server, action_space="A3", reward_type="sparse", curriculum=curriculum
    )
    env.seed(args.seed)
    model = sac_her(
        env,
        args.seed,
        **PAPER_BEST_ROW,
        learning_starts=args.num_envs * 16,
        train_freq=1,
        gradient_steps=round(args.num_envs * args.updates_per_episode),
    )
    start = time.monotonic()
    model.learn(total_timesteps=args.episodes, callback=Progress(env))
    seconds = time.monotonic() - start
    threshold = env.env.threshold
    env.close()

    def policy(obs: dict[str, np.ndarray]) -> np.ndarray:
        return model.predict(obs, deterministic=True)[0]

    result = evaluate(policy, server, episodes=args.eval_episodes, eval_seed=args.eval_seed, action_space="A3")
    result.update(
        seed=args.seed,
        training_episodes=int(model.num_timesteps),
        training_s=round(seconds, 1),
        episodes_per_s=round(model.num_timesteps / seconds, 1),
        final_threshold_m=round(threshold, 4),
        num_envs=args.num_envs,
        updates_per_episode=args.updates_per_episode,
        torch_threads=torch.get_num_threads(),
    )
    return result


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--server", help="reach-server HOST:PORT (default: start a local one)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--episodes", type=int, default=18000)
    parser.add_argument("--num-envs", type=int, default=16)
    parser.add_argument("--updates-per-episode", type=float, default=1.5, help="gradient steps per episode")
    parser.add_argument("--eval-episodes", type=int, default=500)
    parser.add_argument("--eval-seed", type=int, default=DEFAULT_EVAL_SEED, help="reach-agent eval's targets")
    parser.add_argument("--threads", type=int, default=1, help="torch threads (the server takes the other cores)")
    parser.add_argument("--out", type=Path, help="write the result as JSON here")
    args = parser.parse_args()
    torch.set_num_threads(args.threads)

    with contextlib.ExitStack() as stack:
        server = args.server or stack.enter_context(reach_env.LocalServer()).address
        result = train(args, server)
    text = json.dumps(result, indent=2)
    print(text)
    if args.out:
        write_atomically(args.out, text + "\n")


if __name__ == "__main__":
    main()
