"""What ReachEnv and ReachVectorEnv share: the connection (or a local server), the task's
spaces, rewards and curriculum, and checks of the caller's actions."""
from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium import spaces

from reach_env import task
from reach_env.client import ReachClient
from reach_env.lanes import APPEARANCE_PRESETS, Lanes, SessionConfig
from reach_env.server import LocalServer

_JOINT_MARGIN = 0.5  # rad


def episode_seed(rng: np.random.Generator) -> int:
    """The server seed of an episode, drawn from a lane's generator (the only draw per reset)."""
    return int(rng.integers(0, 2**64, dtype=np.uint64))


class EnvCore:
    """``num_envs`` sessions of the task on one server, and the task's definitions."""

    def __init__(
        self,
        num_envs: int,
        server: str | None,
        *,
        action_space: str,
        reward_type: str,
        threshold: float,
        curriculum: task.ThresholdSchedule | None,
        max_tries: int,
        target_mode: str,
        physical_cylinder: bool,
        physics_rate_hz: float,
        sim_timeout_s: float,
        pixels: bool,
        pixel_size: tuple[int, int] | None,
        connection: dict[str, Any],
        appearance: str = "none",
        appearance_per_episode: bool = True,
    ) -> None:
        if reward_type not in task.REWARD_TYPES:
            raise ValueError(f"reward_type must be one of {task.REWARD_TYPES}, got {reward_type!r}")
        if curriculum is None and not (isinstance(threshold, (int, float)) and 0 < threshold <= 1.0):
            raise ValueError(f"threshold must be in (0, 1] m, got {threshold!r}")
        if curriculum is not None and not isinstance(curriculum, task.ThresholdSchedule):
            raise ValueError(f"curriculum must be a reach_env.ThresholdSchedule or None, got {curriculum!r}")
        if appearance not in APPEARANCE_PRESETS:
            raise ValueError(f"appearance must be one of {sorted(APPEARANCE_PRESETS)}, got {appearance!r}")
        if not (isinstance(max_tries, int) and 1 <= max_tries <= 1000):
            raise ValueError(f"max_tries must be an int in 1..1000, got {max_tries!r}")
        self.reward_type = reward_type
        self.curriculum = curriculum
        self._threshold = float(threshold)
        self.max_tries = max_tries
        self.local_server: LocalServer | None = None
        self.client: ReachClient | None = None
        self.lanes: Lanes | None = None
        try:
            if server is None:
                self.local_server = LocalServer().start()
                server = self.local_server.address
            self.client = ReachClient(server, **connection)
            self.spec = self.client.spec()
            self.actions = task.ActionSpace.from_spec(self.spec, action_space)
            frame_size = None
            if pixels:
                frame_size = pixel_size or (self.spec.camera.width, self.spec.camera.height)
            elif pixel_size is not None:
                raise ValueError("pixel_size needs pixels=True")
            config = SessionConfig(
                target_mode,
                physical_cylinder,
                physics_rate_hz,
                sim_timeout_s,
                frame_size,
                appearance,
                appearance_per_episode,
            )
            self.lanes = Lanes(self.client, self.spec, num_envs, config)
        except BaseException:
            self.close()
            raise
        self.frame_size = frame_size
        self.single_observation_space = self._observation_space()
        self.single_action_space = spaces.Box(-1.0, 1.0, (self.actions.dim,), dtype=np.float32)

    def _observation_space(self) -> spaces.Dict:
        # Finite bounds that hold whatever the physics does: positions within 3 m of the
        # world origin and under 4 m (the base stands on the 1.06 m table), joints within
        # their limits plus what a contact may push them past.
        pos_low, pos_high = np.array([-3.0, -3.0, -1.0]), np.array([3.0, 3.0, 4.0])
        q_low = np.array([j.lower for j in self.spec.joints]) - _JOINT_MARGIN
        q_high = np.array([j.upper for j in self.spec.joints]) + _JOINT_MARGIN
        d = {
            "observation": spaces.Box(
                np.concatenate([pos_low, q_low]), np.concatenate([pos_high, q_high]), dtype=np.float64
            ),
            "achieved_goal": spaces.Box(pos_low, pos_high, dtype=np.float64),
            "desired_goal": spaces.Box(pos_low, pos_high, dtype=np.float64),
        }
        if self.frame_size is not None:
            w, h = self.frame_size
            d["pixels"] = spaces.Box(0, 255, (h, w, 3), dtype=np.uint8)
        return spaces.Dict(d)

    @property
    def threshold(self) -> float:
        return self.curriculum.threshold if self.curriculum is not None else self._threshold

    def observations(self, flat: np.ndarray, frames: np.ndarray | None) -> dict[str, np.ndarray]:
        """The dict observation of rows of flat observations (..., 12): the target is only
        the desired goal, so that HER's relabelled goals are the whole story."""
        obs = {
            "observation": np.concatenate([flat[..., task.ACHIEVED], flat[..., task.JOINTS]], axis=-1),
            "achieved_goal": flat[..., task.ACHIEVED].copy(),
            "desired_goal": flat[..., task.DESIRED].copy(),
        }
        if frames is not None:
            obs["pixels"] = frames.copy()
        return obs

    def compute_reward(self, achieved_goal: Any, desired_goal: Any, info: Any = None) -> np.ndarray:
        return task.goal_reward(task.goal_distance(achieved_goal, desired_goal), self.threshold, self.reward_type)

    def joint_targets(self, actions: Any, batch: int | None) -> np.ndarray:
        """Checked actions (``batch`` rows, or one action) to joint targets, one row per env."""
        a = np.asarray(actions, dtype=np.float64)
        want = (self.actions.dim,) if batch is None else (batch, self.actions.dim)
        if a.shape != want:
            raise ValueError(
                f"action must have shape {want} for action space {self.actions.name} "
                f"(joints {[int(j) + 1 for j in self.actions.active]}), got {a.shape}"
            )
        bad = np.argwhere(~np.isfinite(a))
        if bad.size:
            raise ValueError(f"action has a non-finite value (NaN or inf) at index {tuple(int(i) for i in bad[0])}")
        return self.actions.joint_targets(a.reshape(-1, self.actions.dim))

    def finish_episode(self, success: bool) -> None:
        if self.curriculum is not None:
            self.curriculum.record(bool(success))

    def close(self) -> None:
        if self.lanes is not None:
            self.lanes.close()
            self.lanes = None
        if self.client is not None:
            self.client.close()
            self.client = None
        if self.local_server is not None:
            self.local_server.stop()
            self.local_server = None
