"""N sessions on one server, stepped together over BatchStep: the core of ReachEnv (N = 1)
and ReachVectorEnv.

Every reset carries an explicit seed (ResetRequest.seed), so an episode's target depends only
on that seed, never on a session's history. Calls are split into batches of at most the
server's ``max_batch_items``.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Sequence

import numpy as np

from reach_env import task
from reach_env._proto import reach_pb2 as pb
from reach_env.client import ReachClient
from reach_env.errors import ReachError, ReachNotFound


APPEARANCE_PRESETS = {
    "none": pb.APPEARANCE_PRESET_NONE,
    "mild": pb.APPEARANCE_PRESET_MILD,
    "strong": pb.APPEARANCE_PRESET_STRONG,
}


@dataclass(frozen=True)
class SessionConfig:
    target_mode: str = "whole_table"
    physical_cylinder: bool = False
    physics_rate_hz: float = 0.0  # 0: the server's default
    sim_timeout_s: float = 0.0  # simulated seconds per execute; 0: the server's default
    # (width, height) of a raw RGB top-view frame with every observation; None: no frames.
    frame_size: tuple[int, int] | None = None
    # Appearance randomisation (docs/appearance.md): "none", "mild" or "strong", drawn anew
    # every episode (from the episode's seed) unless appearance_per_episode is False.
    appearance: str = "none"
    appearance_per_episode: bool = True

    def check(self) -> None:
        if self.target_mode not in task.TARGET_MODES:
            raise ValueError(f"target_mode must be one of {sorted(task.TARGET_MODES)}, got {self.target_mode!r}")
        for name in ("physics_rate_hz", "sim_timeout_s"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and np.isfinite(v) and v >= 0):
                raise ValueError(f"{name} must be a finite number >= 0 (0: the server's default), got {v!r}")
        if self.appearance not in APPEARANCE_PRESETS:
            raise ValueError(f"appearance must be one of {sorted(APPEARANCE_PRESETS)}, got {self.appearance!r}")
        if self.frame_size is not None:
            w, h = self.frame_size
            if not (isinstance(w, int) and isinstance(h, int) and 1 <= w <= 4096 and 1 <= h <= 4096):
                raise ValueError(f"frame size must be two ints in 1..4096, got {self.frame_size!r}")


@dataclass
class StepOutcome:
    distance: np.ndarray
    settled: np.ndarray
    arm_table: np.ndarray
    clamped: list[list[int]] = field(default_factory=list)


class Lanes:
    """N sessions and the last observation of each (``flat``: N x 12, ``frames``: N x H x W x 3)."""

    def __init__(self, client: ReachClient, spec: pb.Spec, n: int, config: SessionConfig) -> None:
        config.check()
        if not (isinstance(n, int) and n >= 1):
            raise ValueError(f"the number of sessions must be an int >= 1, got {n!r}")
        if spec.max_sessions and n > spec.max_sessions:
            raise ValueError(f"{n} sessions asked, but {client.server} serves at most {spec.max_sessions}")
        self.client, self.n, self.config = client, n, config
        self._max_items = max(1, spec.max_batch_items or n)
        self.flat = np.zeros((n, task.FLAT_SIZE), dtype=np.float64)
        w, h = config.frame_size or (0, 0)
        self.frames = np.zeros((n, h, w, 3), dtype=np.uint8) if config.frame_size else None
        self._mode = task.TARGET_MODES[config.target_mode]
        self._options = pb.SessionOptions(
            physics_rate_hz=config.physics_rate_hz,
            timeout_s=config.sim_timeout_s,
            physical_cylinder=config.physical_cylinder,
            default_target_mode=self._mode,
        )
        if config.appearance != "none":
            self._options.appearance.preset = APPEARANCE_PRESETS[config.appearance]
            self._options.appearance.redraw_per_reset = config.appearance_per_episode
        self.sessions: list[str] = []
        try:
            for _ in range(n):
                self.sessions.append(self._new_session())
        except BaseException:
            self.close()
            raise

    def _new_session(self) -> str:
        # Targets come from each reset's own seed; the session seed draws nothing.
        return self.client.create_session(0, self._options)

    def _renew(self, lanes: Sequence[int]) -> None:
        """New sessions for ``lanes`` (the old ones expired while idle, or the server restarted):
        an episode depends only on its reset, so nothing of the run is lost."""
        for lane in lanes:
            try:
                self.client.close_session(self.sessions[lane])
            except ReachError:
                pass
            self.sessions[lane] = self._new_session()

    def _reset_request(self, seed: int | None, target: Sequence[float] | None) -> pb.ResetRequest:
        if target is not None:
            return pb.ResetRequest(
                target_mode=pb.TARGET_MODE_EXPLICIT, target=pb.Vec3(x=target[0], y=target[1], z=0.0)
            )
        return pb.ResetRequest(target_mode=self._mode, seed=seed)

    def _camera(self) -> pb.CameraRequest | None:
        if self.config.frame_size is None:
            return None
        w, h = self.config.frame_size
        return pb.CameraRequest(width=w, height=h, encoding=pb.IMAGE_ENCODING_RAW_RGB8)

    def _call(self, items: list[pb.BatchItem]) -> list[pb.BatchItemResult]:
        results: list[pb.BatchItemResult] = []
        for start in range(0, len(items), self._max_items):
            results += self.client.batch_step(items[start : start + self._max_items])
        if len(results) != len(items):
            raise ReachError(f"BatchStep on {self.client.server}: {len(results)} results for {len(items)} items")
        return results

    def _store(self, lane: int, obs: pb.Observation, frame: pb.CameraResponse | None) -> None:
        if len(obs.flat) != task.FLAT_SIZE:
            raise ReachError(f"{self.client.server} sent an observation of {len(obs.flat)} values, expected 12")
        self.flat[lane] = obs.flat
        if self.frames is not None and frame is not None:
            h, w = self.frames.shape[1:3]
            if frame.width != w or frame.height != h or len(frame.rgb) != w * h * 3:
                raise ReachError(f"{self.client.server} sent a {frame.width}x{frame.height} frame, expected {w}x{h}")
            self.frames[lane] = np.frombuffer(frame.rgb, dtype=np.uint8).reshape(h, w, 3)

    def reset(
        self,
        lanes: Sequence[int],
        seeds: Sequence[int | None],
        targets: Sequence[Sequence[float] | None] | None = None,
    ) -> None:
        """Starts a new episode in each of ``lanes`` (one call; a second one with new sessions
        when the server no longer knows a session)."""
        try:
            self._reset_once(lanes, seeds, targets)
        except ReachNotFound:
            self._renew(lanes)
            self._reset_once(lanes, seeds, targets)

    def _reset_once(
        self,
        lanes: Sequence[int],
        seeds: Sequence[int | None],
        targets: Sequence[Sequence[float] | None] | None,
    ) -> None:
        camera = self._camera()
        items = []
        for k, lane in enumerate(lanes):
            target = targets[k] if targets is not None else None
            item = pb.BatchItem(
                session_id=self.sessions[lane], reset=True, reset_request=self._reset_request(seeds[k], target)
            )
            if camera is not None:
                item.camera.CopyFrom(camera)
            items.append(item)
        for lane, r in zip(lanes, self._call(items)):
            self._store(lane, r.reset_observation, r.camera if camera is not None else None)

    def step(
        self, joint_targets: np.ndarray, reset_after_seeds: Sequence[int] | None = None
    ) -> tuple[StepOutcome, np.ndarray | None]:
        """Executes row i of ``joint_targets`` (N x 6) in lane i. With ``reset_after_seeds``
        each lane also starts its next episode from that seed in the same call (one round trip
        per one-step episode; not with frames): then the return holds the finished episodes'
        last observations (N x 12) and ``flat`` the new episodes' first ones."""
        camera = self._camera()
        if reset_after_seeds is not None and camera is not None:
            raise ValueError("folded resets cannot return the final frame")
        items = []
        for lane in range(self.n):
            item = pb.BatchItem(session_id=self.sessions[lane], execute=True)
            item.execute_request.joint_targets.extend(joint_targets[lane].tolist())
            if reset_after_seeds is not None:
                item.reset_after = True
                item.reset_after_request.CopyFrom(self._reset_request(reset_after_seeds[lane], None))
            if camera is not None:
                item.camera.CopyFrom(camera)
            items.append(item)
        results = self._call(items)
        outcome = StepOutcome(
            distance=np.empty(self.n), settled=np.empty(self.n, dtype=bool), arm_table=np.empty(self.n, dtype=bool)
        )
        final = np.empty_like(self.flat) if reset_after_seeds is not None else None
        for lane, r in enumerate(results):
            s = r.step
            outcome.distance[lane] = s.distance
            outcome.settled[lane] = s.settled
            outcome.arm_table[lane] = s.observation.contacts.arm_table
            outcome.clamped.append(list(s.clamped_joints))
            self._store(lane, s.observation, r.camera if camera is not None else None)
            if final is not None:
                final[lane] = self.flat[lane]
                self._store(lane, r.reset_observation, None)
        return outcome, final

    def frame(self, lane: int, size: tuple[int, int] | None) -> np.ndarray:
        """The default top view of ``lane`` now, H x W x 3 (``size``: (width, height) or the default)."""
        w, h = size or (0, 0)
        reply = self.client.camera(
            pb.CameraRequest(session_id=self.sessions[lane], width=w, height=h, encoding=pb.IMAGE_ENCODING_RAW_RGB8)
        )
        return np.frombuffer(reply.rgb, dtype=np.uint8).reshape(reply.height, reply.width, 3).copy()

    def close(self) -> None:
        """Closes every session; a server that is gone already dropped them."""
        for session in self.sessions:
            try:
                self.client.close_session(session)
            except ReachError:
                pass
        self.sessions = []
