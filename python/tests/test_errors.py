"""Errors: each is raised quickly, as a named exception whose message says what is wrong, and
the server goes on answering other sessions afterwards."""
from __future__ import annotations

import os
import re
import signal
import time
from pathlib import Path

import numpy as np
import pytest
from conftest import assert_server_answers, closed_port

import reach_env
from reach_env import ReachClient, ReachEnv


@pytest.fixture
def env(address: str):
    e = ReachEnv(address, action_space="A3", max_tries=2)
    yield e
    e.close()


def test_action_of_the_wrong_shape(env: ReachEnv, address: str) -> None:
    env.reset(seed=0)
    for bad in (np.zeros(3), np.zeros((1, 6)), np.zeros(7), 0.5):
        with pytest.raises(ValueError, match=r"action must have shape \(6,\) for action space A3"):
            env.step(bad)
    env.step(np.zeros(6))  # the episode goes on
    assert_server_answers(address)


@pytest.mark.parametrize("value", [np.nan, np.inf, -np.inf])
def test_non_finite_action(env: ReachEnv, address: str, value: float) -> None:
    env.reset(seed=0)
    action = np.zeros(6)
    action[4] = value
    with pytest.raises(ValueError, match=r"non-finite value \(NaN or inf\) at index \(4,\)"):
        env.step(action)
    env.step(np.zeros(6))
    assert_server_answers(address)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"action_space": "A4"}, r"action_space must be one of \['A1', 'A2', 'A3'\]"),
        ({"reward_type": "shaped"}, "reward_type must be one of"),
        ({"target_mode": "corner"}, "target_mode must be one of"),
        ({"threshold": 0.0}, r"threshold must be in \(0, 1\] m"),
        ({"threshold": 1.5}, r"threshold must be in \(0, 1\] m"),
        ({"threshold": float("nan")}, r"threshold must be in \(0, 1\] m"),
        ({"max_tries": 0}, "max_tries must be an int in 1..1000"),
        ({"max_tries": 2.0}, "max_tries must be an int in 1..1000"),
        ({"max_tries": 1001}, "max_tries must be an int in 1..1000"),
        ({"render_mode": "human"}, "render_mode must be None or 'rgb_array'"),
        ({"pixel_size": (32, 32)}, "pixel_size needs pixels=True"),
        ({"pixels": True, "pixel_size": (0, 32)}, "frame size must be two ints"),
        ({"physics_rate_hz": -1.0}, "physics_rate_hz must be a finite number"),
        ({"curriculum": 0.1}, "curriculum must be a reach_env.ThresholdSchedule"),
    ],
)
def test_bad_settings(address: str, kwargs: dict, message: str) -> None:
    t0 = time.monotonic()
    with pytest.raises(ValueError, match=message):
        ReachEnv(address, **kwargs)
    assert time.monotonic() - t0 < 2.0
    assert_server_answers(address)


def test_step_before_reset_and_after_the_episode(env: ReachEnv) -> None:
    with pytest.raises(RuntimeError, match=r"call reset\(\) before step\(\)"):
        env.step(np.zeros(6))
    env.reset(seed=0)
    env.step(np.zeros(6))
    env.step(np.zeros(6))  # max_tries=2: truncated
    with pytest.raises(RuntimeError, match=r"call reset\(\) before step\(\)"):
        env.step(np.zeros(6))


def test_step_reset_render_after_close(address: str) -> None:
    env = ReachEnv(address, render_mode="rgb_array")
    env.reset(seed=0)
    env.close()
    env.close()  # twice is fine
    for call in (lambda: env.step(np.zeros(6)), lambda: env.reset(seed=0), env.render):
        with pytest.raises(RuntimeError, match="the env is closed"):
            call()
    assert_server_answers(address)


def test_unreachable_server_is_unavailable_quickly() -> None:
    address = f"127.0.0.1:{closed_port()}"
    t0 = time.monotonic()
    with pytest.raises(reach_env.ReachUnavailable, match=f"GetSpec on {address}: UNAVAILABLE.*is reach-server running") as e:
        ReachEnv(address, deadline_s=3.0, create_deadline_s=3.0)
    assert time.monotonic() - t0 < 3.5
    assert isinstance(e.value, ConnectionError)


def _wait_until_stopped(pid: int, timeout_s: float = 5.0) -> bool:
    """Whether every thread of ``pid`` reached the stopped state ('T') within the time."""

    def stopped() -> bool:
        tasks = Path(f"/proc/{pid}/task")
        # The name in parentheses may hold spaces: the state follows the last ')'.
        return all(t.joinpath("stat").read_text().rsplit(")", 1)[1].split()[0] == "T" for t in tasks.iterdir())

    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if stopped():
            return True
        time.sleep(0.001)
    return stopped()


def test_hung_server_exceeds_the_deadline(own_server: reach_env.LocalServer, address: str) -> None:
    env = ReachEnv(own_server.address, deadline_s=1.0)
    env.reset(seed=0)
    pid = own_server._process.pid
    os.kill(pid, signal.SIGSTOP)
    try:
        # kill() returns before the signal is taken: on a loaded machine a running server
        # thread could still answer the step.
        assert _wait_until_stopped(pid), "the server did not stop within 5 s"
        t0 = time.monotonic()
        with pytest.raises(reach_env.ReachDeadlineExceeded, match="BatchStep on .*DEADLINE_EXCEEDED.*raise deadline_s") as e:
            env.step(np.zeros(6))
        assert 0.9 < time.monotonic() - t0 < 3.0
        assert isinstance(e.value, TimeoutError)
        assert_server_answers(address)  # another server is not disturbed
    finally:
        os.kill(pid, signal.SIGCONT)
    # Woken up, the hung server answers again.
    env.reset(seed=1)
    env.step(np.zeros(6))
    env.close()
    assert_server_answers(own_server.address)


def test_server_killed_mid_run(own_server: reach_env.LocalServer, address: str) -> None:
    env = ReachEnv(own_server.address, deadline_s=3.0, max_tries=3)
    env.reset(seed=0)
    env.step(np.zeros(6))
    os.kill(own_server._process.pid, signal.SIGKILL)
    own_server._process.wait()
    t0 = time.monotonic()
    with pytest.raises(reach_env.ReachUnavailable, match="UNAVAILABLE"):
        env.step(np.zeros(6))
    assert time.monotonic() - t0 < 3.5
    t0 = time.monotonic()
    env.close()  # the sessions went with the server: closing does not raise or hang
    assert time.monotonic() - t0 < 3.5
    assert_server_answers(address)


def test_a_session_that_expired_while_idle_is_named_and_reset_starts_over() -> None:
    with reach_env.LocalServer(args=("--log-level", "warn", "--idle-timeout", "0.3")) as server:
        env = ReachEnv(server.address, max_tries=2)
        try:
            obs, _ = env.reset(seed=3)
            time.sleep(1.5)  # the server's sweep drops sessions idle for 0.3 s
            with pytest.raises(reach_env.ReachNotFound, match="idle timeout.*reset\\(\\) starts over"):
                env.step(np.zeros(6))
            again, _ = env.reset(seed=3)  # a new session, the same episode
            for key in obs:
                np.testing.assert_array_equal(again[key], obs[key])
            _, _, _, _, info = env.step(np.zeros(6))
            assert np.isfinite(info["distance"])
        finally:
            env.close()


def test_plaintext_to_a_non_loopback_address_is_refused() -> None:
    for address in ("10.0.0.11:50051", "sim1.example.org:50051", "[2001:db8::1]:50051"):
        with pytest.raises(ValueError, match=re.escape(f"refusing plaintext to {address}, which is not loopback: give tls_ca")):
            ReachClient(address)
        with pytest.raises(ValueError, match="refusing plaintext"):
            ReachEnv(address)
    for address in ("127.0.0.1:1", "localhost:1", "[::1]:1", "127.5.6.7:1"):
        ReachClient(address).close()  # loopback: no network call is made
    ReachClient("10.0.0.11:50051", insecure=True).close()


def test_token_rules(address: str, tmp_path) -> None:
    for bad in ("short", "x" * 15, "sixteen chars ok but spaces", "é" * 20):
        with pytest.raises(ValueError, match="the token must be at least 16 printable ASCII characters"):
            ReachClient(address, token=bad)
    token_file = tmp_path / "token"
    token_file.write_text("0123456789abcdef\n")  # trailing whitespace is ignored
    with pytest.raises(ValueError, match="give token or token_file, not both"):
        ReachClient(address, token="0123456789abcdef", token_file=token_file)
    with pytest.raises(ValueError, match="token_file .*missing"):
        ReachClient(address, token_file=tmp_path / "missing")
    # A plain loopback server without a token accepts the header anyway.
    env = ReachEnv(address, token_file=token_file)
    env.reset(seed=0)
    env.close()


def test_connection_option_rules(address: str, tmp_path) -> None:
    with pytest.raises(ValueError, match="tls_cert and tls_key go together"):
        ReachClient(address, tls_ca=tmp_path / "ca.pem", tls_cert=tmp_path / "c.pem")
    with pytest.raises(ValueError, match="need tls_ca"):
        ReachClient(address, tls_server_name="sim1")
    with pytest.raises(ValueError, match="tls_ca .*No such file"):
        ReachClient(address, tls_ca=tmp_path / "ca.pem")
    with pytest.raises(ValueError, match=r"deadline_s must be in \(0, 3600\]"):
        ReachClient(address, deadline_s=0)
    with pytest.raises(ValueError, match="server must be 'host:port'"):
        ReachClient("")
    with pytest.raises(TypeError):
        ReachEnv(address, no_such_option=1)
    assert_server_answers(address)
