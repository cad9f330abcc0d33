"""ReachVectorEnv as a Stable-Baselines3 VecEnv (needs stable-baselines3).

SB3's off-policy algorithms then collect from all sessions in one BatchStep per step, and
its HerReplayBuffer relabels with the env's vectorised ``compute_reward``. ``seed(s)`` gives
session i the seed ``s + i`` at the next reset, as SB3's own VecEnvs do.
"""
from __future__ import annotations

from typing import Any, Sequence

import numpy as np
from stable_baselines3 import SAC, HerReplayBuffer
from stable_baselines3.common.vec_env.base_vec_env import VecEnv, VecEnvIndices

from reach_env.vector_env import ReachVectorEnv


# The paper's best row (SAC on all six joints, sparse reward, HER): its hyperparameters.
PAPER_BEST_ROW: dict[str, Any] = {
    "learning_rate": 3e-4,
    "buffer_size": 20000,
    "batch_size": 64,
    "ent_coef": 0.007,
    "policy_kwargs": {"net_arch": [256, 256]},
}


def sac_her(env: VecEnv, seed: int, **hyperparameters: Any) -> SAC:
    """SB3 SAC with HER (future goals, 4 relabels per transition) on the dict observations
    of ``env``, on the CPU; ``hyperparameters`` go to SAC (e.g. ``**PAPER_BEST_ROW``)."""
    return SAC(
        "MultiInputPolicy",
        env,
        replay_buffer_class=HerReplayBuffer,
        replay_buffer_kwargs={"n_sampled_goal": 4, "goal_selection_strategy": "future"},
        seed=seed,
        device="cpu",
        **hyperparameters,
    )


class ReachSb3VecEnv(VecEnv):
    def __init__(self, env: ReachVectorEnv | None = None, **kwargs: Any) -> None:
        """Wraps ``env``, or a ReachVectorEnv made from ``kwargs``."""
        if env is not None and kwargs:
            raise ValueError("give a ReachVectorEnv or its keyword arguments, not both")
        self.env = env if env is not None else ReachVectorEnv(**kwargs)
        self._actions: np.ndarray | None = None
        super().__init__(self.env.num_envs, self.env.single_observation_space, self.env.single_action_space)

    def reset(self) -> dict[str, np.ndarray]:
        seeds = None if all(s is None for s in self._seeds) else list(self._seeds)
        obs, _ = self.env.reset(seed=seeds)
        self._reset_seeds()
        self._reset_options()
        return obs

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = actions

    def step_wait(self) -> tuple[dict[str, np.ndarray], np.ndarray, np.ndarray, list[dict[str, Any]]]:
        if self._actions is None:
            raise RuntimeError("step_wait() without step_async()")
        actions, self._actions = self._actions, None
        obs, rewards, terminated, truncated, infos = self.env.step(actions)
        done = terminated | truncated
        per_env: list[dict[str, Any]] = []
        for i in range(self.num_envs):
            info: dict[str, Any] = {
                "distance": float(infos["distance"][i]),
                "is_success": bool(infos["is_success"][i]),
                "threshold": float(infos["threshold"][i]),
            }
            if done[i]:
                info["terminal_observation"] = infos["final_observation"][i]
                info["TimeLimit.truncated"] = bool(truncated[i] and not terminated[i])
            per_env.append(info)
        return obs, rewards.astype(np.float32), done, per_env

    def close(self) -> None:
        self.env.close()

    def _indices(self, indices: VecEnvIndices) -> list[int]:
        if indices is None:
            return list(range(self.num_envs))
        if isinstance(indices, int):
            return [indices]
        return list(indices)

    def get_attr(self, attr_name: str, indices: VecEnvIndices = None) -> list[Any]:
        # One env shares its settings across sessions: every index sees the same value.
        value = getattr(self.env, attr_name)
        return [value for _ in self._indices(indices)]

    def set_attr(self, attr_name: str, value: Any, indices: VecEnvIndices = None) -> None:
        setattr(self.env, attr_name, value)

    def env_method(self, method_name: str, *args: Any, indices: VecEnvIndices = None, **kwargs: Any) -> list[Any]:
        method = getattr(self.env, method_name)
        return [method(*args, **kwargs) for _ in self._indices(indices)]

    def env_is_wrapped(self, wrapper_class: type, indices: VecEnvIndices = None) -> list[bool]:
        return [False for _ in self._indices(indices)]

    def get_images(self) -> Sequence[np.ndarray | None]:
        return self.env.frames()
