"""Gymnasium environments for Reach: the HoLLiE arm reaching task served by reach-server.

    import gymnasium as gym
    import reach_env

    with reach_env.LocalServer() as server:
        env = gym.make("ReachHollie-v0", server=server.address, action_space="A3")
        obs, info = env.reset(seed=0)

``ReachVectorEnv`` steps many sessions in one call; ``reach_env.sb3.ReachSb3VecEnv`` makes it
a Stable-Baselines3 VecEnv. See docs/python.md.
"""
from __future__ import annotations

import gymnasium

from reach_env.client import ReachClient
from reach_env.env import ReachEnv
from reach_env.errors import (
    ReachDeadlineExceeded,
    ReachError,
    ReachFailedPrecondition,
    ReachInvalidArgument,
    ReachNotFound,
    ReachResourceExhausted,
    ReachUnauthenticated,
    ReachUnavailable,
)
from reach_env.server import LocalServer, find_reach_server
from reach_env.task import REWARD_TYPES, ThresholdSchedule, goal_reward
from reach_env.vector_env import ReachVectorEnv

__version__ = "0.1.0"

__all__ = [
    "LocalServer",
    "REWARD_TYPES",
    "ReachClient",
    "ReachDeadlineExceeded",
    "ReachEnv",
    "ReachError",
    "ReachFailedPrecondition",
    "ReachInvalidArgument",
    "ReachNotFound",
    "ReachResourceExhausted",
    "ReachUnauthenticated",
    "ReachUnavailable",
    "ReachVectorEnv",
    "ThresholdSchedule",
    "find_reach_server",
    "goal_reward",
]

if "ReachHollie-v0" not in gymnasium.registry:
    gymnasium.register(
        id="ReachHollie-v0",
        entry_point="reach_env.env:ReachEnv",
        vector_entry_point="reach_env.vector_env:ReachVectorEnv",
    )
