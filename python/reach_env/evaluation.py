"""Evaluation on reach-agent's own held-out targets, so that Python agents and Reach's C++
agents are compared on the same episodes.

``reach-agent eval`` starts evaluation episode k from the server seed
``Rng::derived(eval_seed, k).next()`` (rl_client/app/src/evaluation.cc, common/.../rng.h:
xoshiro256++ seeded through splitmix64); ``evaluation_episode_seed`` is that function, and the
default ``eval_seed`` is the one of rl_client/experiments/default.yaml.
"""
from __future__ import annotations

from typing import Any, Callable

import numpy as np

from reach_env.core import EnvCore

DEFAULT_EVAL_SEED = 987654321
THRESHOLDS_M = (0.20, 0.15, 0.10, 0.07, 0.05, 0.03, 0.02, 0.01)
_MASK = (1 << 64) - 1


def _splitmix64(x: int) -> tuple[int, int]:
    x = (x + 0x9E3779B97F4A7C15) & _MASK
    z = x
    z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & _MASK
    z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & _MASK
    return z ^ (z >> 31), x


def _rotl(v: int, k: int) -> int:
    return ((v << k) | (v >> (64 - k))) & _MASK


def evaluation_episode_seed(eval_seed: int, episode: int) -> int:
    """The server seed of evaluation episode ``episode`` (as reach-agent eval draws it)."""
    seed, _ = _splitmix64(eval_seed ^ ((0x9E3779B97F4A7C15 * (episode + 1)) & _MASK))
    s, x = [], seed
    for _ in range(4):
        w, x = _splitmix64(x)
        s.append(w)
    return (_rotl((s[0] + s[3]) & _MASK, 23) + s[0]) & _MASK


def evaluate(
    policy: Callable[[dict[str, np.ndarray]], np.ndarray],
    server: str | None = None,
    *,
    episodes: int = 500,
    eval_seed: int = DEFAULT_EVAL_SEED,
    num_envs: int = 20,
    action_space: str = "A3",
    max_tries: int = 1,
    **connection: Any,
) -> dict[str, Any]:
    """Runs ``policy`` (a batch of dict observations -> a batch of actions in [-1, 1]) on
    ``episodes`` evaluation targets; returns the average distance at each episode's end and
    the success rates at THRESHOLDS_M (an episode of several tries ends at its first reach
    under 1 cm or after ``max_tries``)."""
    if not (isinstance(episodes, int) and episodes >= 1):
        raise ValueError(f"episodes must be an int >= 1, got {episodes!r}")
    core = EnvCore(
        min(num_envs, episodes),
        server,
        action_space=action_space,
        reward_type="sparse",
        threshold=0.01,
        curriculum=None,
        max_tries=max_tries,
        target_mode="whole_table",
        physical_cylinder=False,
        physics_rate_hz=0.0,
        sim_timeout_s=0.0,
        pixels=False,
        pixel_size=None,
        connection=connection,
    )
    try:
        distances = _run(core, policy, episodes, eval_seed)
    finally:
        core.close()
    return {
        "episodes": episodes,
        "eval_seed": eval_seed,
        "avg_distance_m": float(distances.mean()),
        "median_distance_m": float(np.median(distances)),
        "success": {f"{t:g}": float((distances < t).mean()) for t in THRESHOLDS_M},
    }


def _run(core: EnvCore, policy: Callable[[dict[str, np.ndarray]], np.ndarray], episodes: int, eval_seed: int) -> np.ndarray:
    lanes = core.lanes
    assert lanes is not None
    n = lanes.n
    out = np.empty(episodes)
    for first in range(0, episodes, n):
        wave = min(n, episodes - first)
        # Lanes beyond the wave run on targets of their own and are ignored.
        seeds = [evaluation_episode_seed(eval_seed, first + i) if i < wave else None for i in range(n)]
        lanes.reset(range(n), seeds)
        open_ = np.arange(n) < wave
        for _ in range(core.max_tries):
            obs = core.observations(lanes.flat, None)
            outcome, _ = lanes.step(core.joint_targets(policy(obs), n))
            ends = open_ & (outcome.distance < 0.01)
            for i in np.flatnonzero(open_):
                out[first + i] = outcome.distance[i]
            open_ &= ~ends
            if not open_.any():
                break
    return out
