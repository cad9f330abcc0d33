"""ReachVectorEnv: N sessions stepped in one BatchStep call, as a gymnasium VectorEnv.

Lane i behaves exactly as a ReachEnv reset with seed ``seed + i`` (Gymnasium's convention for
an int seed): its episodes draw their server seeds from its own generator in the same order.
Finished lanes are reset automatically (Gymnasium 0.29's vector API): the returned observation
is the next episode's first, the finished one's last is in ``infos["final_observation"]``.
One-step episodes without frames fold that reset into the step's call (BatchItem.reset_after):
one round trip per vector step.
"""
from __future__ import annotations

from typing import Any, Sequence

import numpy as np
from gymnasium.utils import seeding
from gymnasium.vector import VectorEnv

from reach_env import task
from reach_env.core import EnvCore, episode_seed


class ReachVectorEnv(VectorEnv):
    """``num_envs`` sessions of the task on one server; keyword arguments as ReachEnv's."""

    metadata = {"render_modes": ["rgb_array"], "autoreset": True}

    def __init__(
        self,
        num_envs: int = 16,
        server: str | None = None,
        *,
        action_space: str = "A3",
        reward_type: str = "sparse",
        threshold: float = 0.05,
        curriculum: task.ThresholdSchedule | None = None,
        max_tries: int = 1,
        target_mode: str = "whole_table",
        physical_cylinder: bool = False,
        physics_rate_hz: float = 0.0,
        sim_timeout_s: float = 0.0,
        pixels: bool = False,
        pixel_size: tuple[int, int] | None = None,
        appearance: str = "none",
        appearance_per_episode: bool = True,
        render_mode: str | None = None,
        render_size: tuple[int, int] | None = None,
        max_episode_steps: int | None = None,
        **connection: Any,
    ) -> None:
        """``max_episode_steps`` (what gymnasium.make_vec passes) stands for max_tries when set."""
        if max_episode_steps is not None:
            max_tries = max_episode_steps
        if render_mode is not None and render_mode != "rgb_array":
            raise ValueError(f"render_mode must be None or 'rgb_array', got {render_mode!r}")
        self._core = EnvCore(
            num_envs,
            server,
            action_space=action_space,
            reward_type=reward_type,
            threshold=threshold,
            curriculum=curriculum,
            max_tries=max_tries,
            target_mode=target_mode,
            physical_cylinder=physical_cylinder,
            physics_rate_hz=physics_rate_hz,
            sim_timeout_s=sim_timeout_s,
            pixels=pixels,
            pixel_size=pixel_size,
            connection=connection,
            appearance=appearance,
            appearance_per_episode=appearance_per_episode,
        )
        super().__init__(num_envs, self._core.single_observation_space, self._core.single_action_space)
        self.render_mode = render_mode
        self.render_size = render_size
        self._rngs: list[np.random.Generator] | None = None
        self._tries = np.zeros(num_envs, dtype=np.int64)
        self._started = False

    @property
    def threshold(self) -> float:
        return self._core.threshold

    def _lanes(self):  # type: ignore[no-untyped-def]
        if self._core.lanes is None:
            raise RuntimeError("the vector env is closed")
        return self._core.lanes

    def _obs(self) -> dict[str, np.ndarray]:
        lanes = self._lanes()
        return self._core.observations(lanes.flat, lanes.frames)

    def reset(
        self, *, seed: int | Sequence[int | None] | None = None, options: dict[str, Any] | None = None
    ) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
        if options:
            raise ValueError("ReachVectorEnv.reset takes no options (ReachEnv.reset places explicit targets)")
        seeds = _lane_seeds(seed, self.num_envs)
        if self._rngs is None or seed is not None:
            rngs = self._rngs or [None] * self.num_envs
            self._rngs = [seeding.np_random(s)[0] if (s is not None or r is None) else r for s, r in zip(seeds, rngs)]
        lanes = self._lanes()
        lanes.reset(range(self.num_envs), [episode_seed(r) for r in self._rngs])
        self._tries[:] = 0
        self._started = True
        return self._obs(), {}

    def step(
        self, actions: Any
    ) -> tuple[dict[str, np.ndarray], np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        if not self._started:
            raise RuntimeError("call reset() before step()")
        assert self._rngs is not None
        core, lanes = self._core, self._lanes()
        targets = core.joint_targets(actions, self.num_envs)
        fold = core.max_tries == 1 and lanes.frames is None
        next_seeds = [episode_seed(r) for r in self._rngs] if fold else None
        outcome, final_flat = lanes.step(targets, next_seeds)
        last = core.observations(final_flat if fold else lanes.flat, lanes.frames)
        threshold = core.threshold
        rewards = core.compute_reward(last["achieved_goal"], last["desired_goal"])
        success = task.goal_distance(last["achieved_goal"], last["desired_goal"]) < threshold
        self._tries += 1
        terminated = success | (core.max_tries == 1)
        truncated = ~terminated & (self._tries >= core.max_tries)
        done = terminated | truncated
        for i in np.flatnonzero(done):
            core.finish_episode(bool(success[i]))
        if not fold and done.any():
            finished = [int(i) for i in np.flatnonzero(done)]
            lanes.reset(finished, [episode_seed(self._rngs[i]) for i in finished])
        self._tries[done] = 0
        infos = self._infos(outcome, success, threshold, last, done)
        return self._obs() if done.any() or fold else last, rewards, terminated, truncated, infos

    def _infos(self, outcome, success, threshold, last, done) -> dict[str, Any]:  # type: ignore[no-untyped-def]
        everywhere = np.ones(self.num_envs, dtype=bool)
        infos: dict[str, Any] = {
            "distance": outcome.distance,
            "_distance": everywhere,
            "is_success": success,
            "_is_success": everywhere,
            "threshold": np.full(self.num_envs, threshold),
            "_threshold": everywhere,
            "arm_table_contact": outcome.arm_table,
            "_arm_table_contact": everywhere,
        }
        if done.any():
            final = np.empty(self.num_envs, dtype=object)
            final_info = np.empty(self.num_envs, dtype=object)
            for i in np.flatnonzero(done):
                final[i] = {k: v[i] for k, v in last.items()}
                final_info[i] = {
                    "distance": float(outcome.distance[i]),
                    "is_success": bool(success[i]),
                    "threshold": threshold,
                }
            infos.update(
                final_observation=final, _final_observation=done, final_info=final_info, _final_info=done.copy()
            )
        return infos

    def compute_reward(self, achieved_goal: Any, desired_goal: Any, info: Any = None) -> np.ndarray:
        return self._core.compute_reward(achieved_goal, desired_goal, info)

    def render(self) -> np.ndarray | None:  # type: ignore[override]
        """The top view of the first session (rgb_array)."""
        if self.render_mode is None:
            return None
        return self._lanes().frame(0, self.render_size)

    def frames(self) -> list[np.ndarray]:
        """The top view of every session now."""
        lanes = self._lanes()
        return [lanes.frame(i, self.render_size) for i in range(self.num_envs)]

    def close_extras(self, **kwargs: Any) -> None:
        self._core.close()


def _lane_seeds(seed: int | Sequence[int | None] | None, n: int) -> list[int | None]:
    if seed is None:
        return [None] * n
    if isinstance(seed, (int, np.integer)):
        if seed < 0:
            raise ValueError(f"seed must be >= 0, got {seed}")
        return [int(seed) + i for i in range(n)]
    seeds = list(seed)
    if len(seeds) != n:
        raise ValueError(f"give one seed per env: {n} envs, {len(seeds)} seeds")
    return [None if s is None else int(s) for s in seeds]
