#!/usr/bin/env python3
"""Throughput of reach_env against a local reach-server (docs/benchmarks.md records the figures).

- vector: ReachVectorEnv with --num-envs sessions, one-step random A3 episodes, one BatchStep
  per vector step: episodes per second, server included.
- single: ReachEnv, one step + one reset per episode: episodes per second, and the Python
  overhead per call (the wall time of step()/reset() minus the time inside the gRPC call).

    PYTHONPATH=python:../shared/python python3 python/benchmarks/bench_env.py [--seconds 10]
"""
from __future__ import annotations

import argparse
import contextlib
import json
import time
from typing import Any

import numpy as np

import reach_env
from reach_env.client import ReachClient


class TimedClient:
    """Adds up the wall time spent inside ReachClient calls."""

    def __init__(self) -> None:
        self.seconds = 0.0
        self.calls = 0
        self._original = ReachClient._call

    def __enter__(self) -> "TimedClient":
        timer = self

        def timed(client: ReachClient, *args: Any, **kwargs: Any) -> Any:
            start = time.perf_counter()
            try:
                return timer._original(client, *args, **kwargs)
            finally:
                timer.seconds += time.perf_counter() - start
                timer.calls += 1

        ReachClient._call = timed  # type: ignore[method-assign]
        return self

    def __exit__(self, *exc: object) -> None:
        ReachClient._call = self._original  # type: ignore[method-assign]


def bench_vector(server: str, num_envs: int, seconds: float) -> dict[str, float]:
    env = reach_env.ReachVectorEnv(num_envs, server, action_space="A3")
    rng = np.random.default_rng(0)
    env.reset(seed=0)
    for _ in range(10):  # warm-up
        env.step(rng.uniform(-1, 1, (num_envs, env.single_action_space.shape[0])))
    steps, start = 0, time.perf_counter()
    while time.perf_counter() - start < seconds:
        env.step(rng.uniform(-1, 1, (num_envs, env.single_action_space.shape[0])))
        steps += 1
    wall = time.perf_counter() - start
    env.close()
    return {"num_envs": num_envs, "episodes_per_s": round(steps * num_envs / wall, 1)}


def bench_single(server: str, seconds: float) -> dict[str, float]:
    env = reach_env.ReachEnv(server, action_space="A3")
    rng = np.random.default_rng(0)
    env.reset(seed=0)
    episodes = 0
    with TimedClient() as timer:
        start = time.perf_counter()
        while time.perf_counter() - start < seconds:
            env.step(rng.uniform(-1, 1, 6))
            env.reset()
            episodes += 1
        wall = time.perf_counter() - start
    env.close()
    return {
        "episodes_per_s": round(episodes / wall, 1),
        "call_us": round(wall / timer.calls * 1e6, 1),
        "python_overhead_us_per_call": round((wall - timer.seconds) / timer.calls * 1e6, 1),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--server", help="reach-server HOST:PORT (default: start a local one)")
    parser.add_argument("--num-envs", type=int, default=16)
    parser.add_argument("--seconds", type=float, default=10.0)
    args = parser.parse_args()
    with contextlib.ExitStack() as stack:
        server = args.server or stack.enter_context(reach_env.LocalServer()).address
        result = {
            "vector": bench_vector(server, args.num_envs, args.seconds),
            "single": bench_single(server, args.seconds),
        }
    print(json.dumps(result, indent=2))


if __name__ == "__main__":
    main()
