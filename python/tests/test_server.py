"""LocalServer: finding the binary, starting and stopping it."""
from __future__ import annotations

from pathlib import Path

import pytest
from conftest import assert_server_answers

import reach_env
from reach_env import LocalServer, find_reach_server
from reach_env import server as server_module


def test_missing_binary_names_where_it_looked(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    with pytest.raises(FileNotFoundError, match="reach-server binary '.*/nope' does not exist or is not executable"):
        LocalServer(binary=tmp_path / "nope")
    missing_env = tmp_path / "env-bin"
    missing_build = tmp_path / "build" / "bin" / "reach-server"
    monkeypatch.setenv("REACH_SERVER_BIN", str(missing_env))
    monkeypatch.setattr(server_module, "_SOURCE_BUILD", missing_build)
    monkeypatch.setenv("PATH", str(tmp_path))
    with pytest.raises(FileNotFoundError) as e:
        find_reach_server()
    message = str(e.value)
    assert str(missing_env) in message and str(missing_build) in message and "not on PATH" in message
    with pytest.raises(FileNotFoundError):
        LocalServer()


def test_not_executable_binary_is_refused(tmp_path: Path) -> None:
    plain = tmp_path / "reach-server"
    plain.write_text("not a program")
    with pytest.raises(FileNotFoundError, match="not executable"):
        LocalServer(binary=plain)


def test_reach_server_bin_is_honoured(server: LocalServer, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    link = tmp_path / "my-reach-server"
    link.symlink_to(server.binary)
    monkeypatch.setenv("REACH_SERVER_BIN", str(link))
    assert find_reach_server() == str(link)
    with LocalServer() as s:
        assert s.binary == str(link)
        assert_server_answers(s.address)
    # An explicit binary wins over the environment.
    assert find_reach_server(server.binary) == server.binary


def test_start_and_stop(tmp_path: Path) -> None:
    s = LocalServer(threads=1)
    assert not s.running and s.address == ""
    assert s.start() is s and s.running
    host, port = s.address.rsplit(":", 1)
    assert host == "127.0.0.1" and int(port) == s.port > 0
    assert s.start() is s  # idempotent: the same process
    assert_server_answers(s.address)
    assert s.stop() == 0  # SIGTERM: a clean shutdown
    assert not s.running
    assert s.stop() is None
    with pytest.raises(reach_env.ReachUnavailable):
        reach_env.ReachEnv(s.address, create_deadline_s=3.0)


def test_two_servers_get_their_own_ports() -> None:
    with LocalServer(threads=1) as a, LocalServer(threads=1) as b:
        assert a.port != b.port
        assert_server_answers(a.address)
        assert_server_answers(b.address)


def test_server_that_fails_to_start_reports_its_output() -> None:
    with pytest.raises(RuntimeError, match=r"did not report its address.*its output:(.|\n)*--no-such-flag"):
        LocalServer(args=["--no-such-flag"], startup_timeout_s=20).start()


def test_bad_threads_are_refused() -> None:
    for bad in (0, -1, 1.5):
        with pytest.raises(ValueError, match="threads must be an int >= 1"):
            LocalServer(threads=bad)


def test_args_reach_the_server() -> None:
    with LocalServer(args=["--max-sessions", "2", "--log-level", "warn"]) as s:
        with pytest.raises(ValueError, match="3 sessions asked, but .* serves at most 2"):
            reach_env.ReachVectorEnv(3, s.address)
        vec = reach_env.ReachVectorEnv(2, s.address)
        vec.reset(seed=0)
        vec.close()
