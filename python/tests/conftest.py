"""Fixtures of the reach_env tests: one real reach-server for the session (LocalServer, which
finds the binary through $REACH_SERVER_BIN or build/bin), and private servers for the tests
that stop, hang or kill theirs."""
from __future__ import annotations

import os
import signal
import socket
import sys
from pathlib import Path
from typing import Iterator

import numpy as np
import pytest

# Run from a source tree without PYTHONPATH: the package next to this folder.
sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

import reach_env  # noqa: E402


@pytest.fixture(scope="session")
def server() -> Iterator[reach_env.LocalServer]:
    with reach_env.LocalServer(threads=2) as s:
        yield s


@pytest.fixture(scope="session")
def address(server: reach_env.LocalServer) -> str:
    return server.address


@pytest.fixture
def own_server() -> Iterator[reach_env.LocalServer]:
    """A server of this test's own, for tests that stop or kill it."""
    s = reach_env.LocalServer(threads=1).start()
    yield s
    process = s._process
    if process is not None and process.poll() is None:
        os.kill(process.pid, signal.SIGCONT)
    s.stop()


@pytest.fixture(autouse=True)
def _no_token_from_environment(monkeypatch: pytest.MonkeyPatch) -> None:
    # A REACH_TOKEN of the caller's would reach the clients (and servers started here).
    monkeypatch.delenv("REACH_TOKEN", raising=False)


def closed_port() -> int:
    """A loopback port nothing listens on (bound, then released)."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def assert_server_answers(address: str) -> None:
    """A new session on ``address`` resets and steps: the server survived what came before."""
    env = reach_env.ReachEnv(address, action_space="A1")
    try:
        obs, _ = env.reset(seed=1)
        assert env.observation_space.contains(obs)
        _, reward, terminated, _, info = env.step(np.zeros(3, dtype=np.float32))
        assert terminated and reward in (0.0, 1.0) and np.isfinite(info["distance"])
    finally:
        env.close()


def reaching_target(address: str, action: np.ndarray, action_space: str, misses: int = 0) -> np.ndarray:
    """The hand's position after ``misses`` steps of all -1 and then ``action`` from the home
    pose: a target there is reached by repeating those steps (the physics is deterministic)."""
    env = reach_env.ReachEnv(address, action_space=action_space, max_tries=misses + 1, threshold=1e-6)
    try:
        env.reset(seed=0)
        for _ in range(misses):
            env.step(-np.ones_like(action))
        obs, *_ = env.step(action)
        return obs["achieved_goal"]
    finally:
        env.close()
