"""ReachEnv: the HoLLiE reaching task of reach-server as a goal-conditioned gymnasium.Env."""
from __future__ import annotations

from typing import Any, SupportsFloat

import gymnasium as gym
import numpy as np

from reach_env import task
from reach_env.core import EnvCore, episode_seed


class ReachEnv(gym.Env[dict, np.ndarray]):
    """One session of the reaching task.

    Observations are dicts as HER expects: ``observation`` (end effector xyz and q1..q6),
    ``achieved_goal`` (end effector xyz), ``desired_goal`` (target xyz) and, with
    ``pixels=True``, ``pixels`` (the top-view frame, H x W x 3). Actions are normalised to
    [-1, 1] per active joint of ``action_space`` (A1: joints 1-3, A2: 1-3 and 5, A3: all six).
    An episode is ``max_tries`` executes and ends early when the hand is within the threshold.

    ``server``: "host:port" of a running reach-server, or None to start a local one for the
    lifetime of the env. Connection options (``token``, ``token_file``, ``tls_ca``,
    ``tls_cert``, ``tls_key``, ``tls_server_name``, ``insecure``, ``deadline_s``) go to
    ReachClient. ``reset(seed=...)`` makes the episodes that follow reproducible bit for bit:
    each reset draws the server's target seed from the env's generator.
    ``reset(options={"target": (x, y)})`` places the target at a given table position.
    ``appearance`` ("none", "mild", "strong") randomises light, surfaces, clutter, camera and
    sensor on the server (docs/appearance.md), drawn anew every episode from its seed unless
    ``appearance_per_episode`` is False; the targets do not depend on it.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 4}

    def __init__(
        self,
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
        **connection: Any,
    ) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be None or 'rgb_array', got {render_mode!r}")
        self.render_mode = render_mode
        self.render_size = render_size
        self._core = EnvCore(
            1,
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
        self.observation_space = self._core.single_observation_space
        self.action_space = self._core.single_action_space
        self._tries = 0
        self._active = False

    @property
    def threshold(self) -> float:
        """The success threshold now (the curriculum's, when there is one)."""
        return self._core.threshold

    @property
    def spec_proto(self):  # type: ignore[no-untyped-def]
        """The server's Spec message (robot, action spaces, camera, table)."""
        return self._core.spec

    def _obs(self) -> dict[str, np.ndarray]:
        lanes = self._core.lanes
        assert lanes is not None, "the env is closed"
        frames = lanes.frames[0] if lanes.frames is not None else None
        return self._core.observations(lanes.flat[0], frames)

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
        super().reset(seed=seed)
        target = _target_option(options)
        lanes = self._require_open()
        lanes.reset([0], [episode_seed(self.np_random)], [target])
        self._tries = 0
        self._active = True
        return self._obs(), {"threshold": self.threshold}

    def step(self, action: Any) -> tuple[dict[str, np.ndarray], SupportsFloat, bool, bool, dict[str, Any]]:
        lanes = self._require_open()
        if not self._active:
            raise RuntimeError("the episode is over (or never began): call reset() before step()")
        targets = self._core.joint_targets(action, None)
        outcome, _ = lanes.step(targets)
        obs = self._obs()
        threshold = self.threshold
        reward = float(self._core.compute_reward(obs["achieved_goal"], obs["desired_goal"]))
        # Success is judged on the goals, as compute_reward judges relabelled ones; the
        # server's distance (to a pushed physical cylinder, say) is in info.
        success = float(task.goal_distance(obs["achieved_goal"], obs["desired_goal"])) < threshold
        self._tries += 1
        terminated = success or self._core.max_tries == 1
        truncated = not terminated and self._tries >= self._core.max_tries
        if terminated or truncated:
            self._active = False
            self._core.finish_episode(success)
        info = {
            "distance": float(outcome.distance[0]),
            "is_success": success,
            "threshold": threshold,
            "settled": bool(outcome.settled[0]),
            "arm_table_contact": bool(outcome.arm_table[0]),
            "clamped_joints": outcome.clamped[0],
        }
        return obs, reward, terminated, truncated, info

    def compute_reward(self, achieved_goal: Any, desired_goal: Any, info: Any = None) -> Any:
        """Rewards of (batches of) goals at the current threshold, as HER relabelling needs."""
        r = self._core.compute_reward(achieved_goal, desired_goal, info)
        return float(r) if r.ndim == 0 else r

    def render(self) -> np.ndarray | None:  # type: ignore[override]
        if self.render_mode is None:
            gym.logger.warn("render() without render_mode: pass render_mode='rgb_array' to the env")
            return None
        return self._require_open().frame(0, self.render_size)

    def close(self) -> None:
        self._active = False
        self._core.close()

    def _require_open(self):  # type: ignore[no-untyped-def]
        if self._core.lanes is None:
            raise RuntimeError("the env is closed")
        return self._core.lanes


def _target_option(options: dict[str, Any] | None) -> tuple[float, float] | None:
    if not options:
        return None
    unknown = set(options) - {"target"}
    if unknown:
        raise ValueError(f"unknown reset options {sorted(unknown)}; the only one is 'target': (x, y)")
    t = np.asarray(options["target"], dtype=np.float64).ravel()
    if t.shape not in ((2,), (3,)) or not np.all(np.isfinite(t)):
        raise ValueError(f"options['target'] must be a finite (x, y) table position, got {options['target']!r}")
    return float(t[0]), float(t[1])
