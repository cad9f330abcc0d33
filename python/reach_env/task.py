"""The reaching task as the server describes it: action spaces, rewards and the threshold curriculum.

Mirrors the C++ agent's definitions (common/src/action_space.cc, rl_client/core/.../reward.h,
curriculum.h), so an agent trained here meets the same task.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from reach_env._proto import reach_pb2 as pb

REWARD_TYPES = ("sparse", "dense", "extra_dense")
TARGET_MODES = {
    "whole_table": pb.TARGET_MODE_WHOLE_TABLE,
    "half_table": pb.TARGET_MODE_HALF_TABLE,
    "fixed": pb.TARGET_MODE_FIXED,
}
# Observation.flat: ee xyz, target xyz, q1..q6. The policy's "observation" leaves the target
# out: it is the desired goal, and HER relabels that one only.
ACHIEVED = slice(0, 3)
DESIRED = slice(3, 6)
JOINTS = slice(6, 12)
FLAT_SIZE = 12


def goal_reward(distance: np.ndarray | float, threshold: float, reward_type: str) -> np.ndarray:
    """The paper's rewards: sparse 1 if d < tau else 0; dense 1 if d < tau else -d;
    extra dense 3 if d < tau / 2, 1 if d < tau, else -d."""
    d = np.asarray(distance, dtype=np.float64)
    if reward_type == "sparse":
        return (d < threshold).astype(np.float64)
    if reward_type == "dense":
        return np.where(d < threshold, 1.0, -d)
    if reward_type == "extra_dense":
        return np.where(d < threshold / 2, 3.0, np.where(d < threshold, 1.0, -d))
    raise ValueError(f"reward_type must be one of {REWARD_TYPES}, got {reward_type!r}")


def goal_distance(achieved: np.ndarray, desired: np.ndarray) -> np.ndarray:
    a = np.asarray(achieved, dtype=np.float64)
    d = np.asarray(desired, dtype=np.float64)
    if a.shape != d.shape or a.shape[-1:] != (3,):
        raise ValueError(
            f"achieved_goal and desired_goal must have the same shape (..., 3), got {a.shape} and {d.shape}"
        )
    return np.linalg.norm(a - d, axis=-1)


@dataclass(frozen=True)
class ActionSpace:
    """Joint-target bounds of a named action space; dimensions with low == high are fixed."""

    name: str
    low: np.ndarray
    high: np.ndarray
    active: np.ndarray  # joint indices with low < high, in order

    @staticmethod
    def from_spec(spec: pb.Spec, name: str) -> "ActionSpace":
        names = [a.name for a in spec.action_spaces]
        for a in spec.action_spaces:
            if a.name == name:
                low, high = np.array(a.low, dtype=np.float64), np.array(a.high, dtype=np.float64)
                return ActionSpace(name, low, high, np.flatnonzero(high > low))
        raise ValueError(f"action_space must be one of {names} (the server's), got {name!r}")

    @property
    def dim(self) -> int:
        return int(self.active.size)

    def joint_targets(self, normalised: np.ndarray) -> np.ndarray:
        """Rows of normalised actions in [-1, 1] (clipped) to rows of absolute joint targets."""
        a = np.clip(np.asarray(normalised, dtype=np.float64), -1.0, 1.0)
        targets = np.broadcast_to(self.low, a.shape[:-1] + self.low.shape).copy()
        lo, hi = self.low[self.active], self.high[self.active]
        targets[..., self.active] = lo + 0.5 * (a + 1.0) * (hi - lo)
        return targets


class ThresholdSchedule:
    """The SB3 runs' curriculum: after ``streak`` successful episodes in a row lower the
    threshold by ``large_step`` while it is at or above ``switch_at``, by ``small_step`` below,
    never under ``floor`` (rl_client/core/.../curriculum.h, ConsecutiveSuccessScheduler)."""

    def __init__(
        self,
        start: float = 0.20,
        floor: float = 0.02,
        streak: int = 15,
        large_step: float = 0.02,
        small_step: float = 0.01,
        switch_at: float = 0.11,
    ) -> None:
        if not (0 < floor <= start <= 1.0):
            raise ValueError(f"need 0 < floor <= start <= 1 m, got floor={floor}, start={start}")
        if not (isinstance(streak, int) and streak >= 1):
            raise ValueError(f"streak must be a positive int, got {streak!r}")
        if not (large_step > 0 and small_step > 0):
            raise ValueError("large_step and small_step must be > 0")
        self.start, self.floor, self.required = float(start), float(floor), streak
        self.large_step, self.small_step, self.switch_at = large_step, small_step, switch_at
        self.threshold = self.start
        self.streak = 0

    def record(self, success: bool) -> bool:
        """One finished training episode; True when the threshold was lowered."""
        self.streak = self.streak + 1 if success else 0
        if self.streak < self.required or self.threshold <= self.floor + 1e-12:
            return False
        self.streak = 0
        # The tolerance lets 0.11 reached by repeated subtraction still count as >= 0.11.
        step = self.large_step if self.threshold >= self.switch_at - 1e-9 else self.small_step
        self.threshold = max(self.floor, self.threshold - step)
        return True
