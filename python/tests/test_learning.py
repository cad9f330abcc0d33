"""SAC + HER learns the one-step reaching task from ReachSb3VecEnv (ctest label "learning"):
after a few thousand episodes its deterministic policy reaches far more of 100 held-out
targets within 10 cm than a random policy does on the same targets."""
from __future__ import annotations

import time

import numpy as np
import torch

from reach_env import ReachEnv
from reach_env.sb3 import ReachSb3VecEnv, sac_her

EPISODES = 4000
HELD_OUT_SEED = 987_654  # training lanes get seeds 0..7
THRESHOLD = 0.10


def _success_rate(address: str, act) -> float:  # type: ignore[no-untyped-def]
    env = ReachEnv(address, action_space="A1", threshold=THRESHOLD)
    try:
        obs, _ = env.reset(seed=HELD_OUT_SEED)
        successes = 0
        for _ in range(100):
            _, _, terminated, _, info = env.step(act(obs))
            assert terminated
            successes += info["is_success"]
            obs, _ = env.reset()
        return successes / 100
    finally:
        env.close()


def test_sac_her_learns_to_reach(address: str) -> None:
    # One thread: the updates are small, and OpenMP threads beside the server on 2 cores spin
    # (five times slower than one thread).
    torch.set_num_threads(1)
    rng = np.random.default_rng(0)
    random_rate = _success_rate(address, lambda obs: rng.uniform(-1, 1, 3).astype(np.float32))

    venv = ReachSb3VecEnv(num_envs=8, server=address, action_space="A1", reward_type="sparse", threshold=THRESHOLD)
    try:
        venv.seed(0)
        model = sac_her(
            venv,
            0,
            learning_rate=1e-3,
            learning_starts=400,
            batch_size=256,
            gamma=0.0,  # one-step episodes: nothing to bootstrap
            gradient_steps=6,
            policy_kwargs={"net_arch": [64, 64]},
        )
        t0 = time.monotonic()
        model.learn(EPISODES)
        train_s = time.monotonic() - t0
    finally:
        venv.close()
    learned_rate = _success_rate(address, lambda obs: model.predict(obs, deterministic=True)[0])
    print(f"success at {THRESHOLD:g} m: random {random_rate:.2f}, SAC+HER {learned_rate:.2f} after {EPISODES} episodes ({train_s:.0f} s)")
    assert random_rate < 0.2
    assert learned_rate >= max(0.5, 3 * random_rate)
