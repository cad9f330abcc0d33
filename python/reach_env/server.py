"""A local headless reach-server for the duration of a ``with`` block (as reach-agent starts one).

The binary is ``binary`` when given, else $REACH_SERVER_BIN, else ``build/bin/reach-server`` of
the source tree this package sits in, else ``reach-server`` on PATH. The server listens on a
free loopback port that it picks itself and reports on its first line of output.
"""
from __future__ import annotations

import os
import shutil
import signal
import subprocess
import sys
import threading
from collections import deque
from pathlib import Path
from typing import Sequence

_READY = "reach-server listening on "
_SOURCE_BUILD = Path(__file__).resolve().parent.parent.parent / "build" / "bin" / "reach-server"


def find_reach_server(binary: str | os.PathLike[str] | None = None) -> str:
    """The reach-server to run; FileNotFoundError naming every place looked at when there is none."""
    if binary is not None:
        path = Path(binary)
        if path.is_file() and os.access(path, os.X_OK):
            return os.path.abspath(path)
        raise FileNotFoundError(f"reach-server binary {os.fspath(binary)!r} does not exist or is not executable")
    candidates = [os.environ.get("REACH_SERVER_BIN"), str(_SOURCE_BUILD), shutil.which("reach-server")]
    for c in candidates:
        if c and Path(c).is_file() and os.access(c, os.X_OK):
            # Absolute: a relative $REACH_SERVER_BIN must not depend on the cwd of later calls.
            return os.path.abspath(c)
    env_bin = os.environ.get("REACH_SERVER_BIN")
    where = f"$REACH_SERVER_BIN={env_bin!r} is not an executable file" if env_bin else "$REACH_SERVER_BIN is unset"
    raise FileNotFoundError(
        f"no reach-server found: {where}, not at {_SOURCE_BUILD} and not on PATH; build it "
        "(scripts/setup.sh build reach-server) or pass binary="
    )


def _die_with_parent() -> None:  # pragma: no cover - runs in the child
    # Linux: the server gets SIGTERM when the process that started it dies, even by SIGKILL.
    try:
        import ctypes

        ctypes.CDLL("libc.so.6", use_errno=True).prctl(1, signal.SIGTERM)  # PR_SET_PDEATHSIG
    except (OSError, AttributeError):
        pass


class LocalServer:
    """``with LocalServer() as server: ReachEnv(server.address)``; also start() / stop()."""

    def __init__(
        self,
        binary: str | os.PathLike[str] | None = None,
        args: Sequence[str] = ("--log-level", "warn"),
        threads: int | None = None,
        startup_timeout_s: float = 30.0,
    ) -> None:
        self.binary = find_reach_server(binary)
        self.args = list(args)
        if threads is not None:
            if not (isinstance(threads, int) and threads >= 1):
                raise ValueError(f"threads must be an int >= 1, got {threads!r}")
            self.args += ["--threads", str(threads)]
        self.startup_timeout_s = startup_timeout_s
        self.address = ""
        self.port = 0
        self._process: subprocess.Popen[str] | None = None
        self._output: deque[str] = deque(maxlen=50)
        self._pump_thread: threading.Thread | None = None

    def start(self) -> "LocalServer":
        if self._process is not None:
            return self
        args = list(self.args)
        if not any(a == "--listen" or a.startswith("--listen=") for a in args):
            args = ["--listen", "127.0.0.1:0", *args]
        self._process = subprocess.Popen(
            [self.binary, *args],
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            text=True,
            start_new_session=True,
            preexec_fn=_die_with_parent if sys.platform.startswith("linux") else None,
        )
        ready = threading.Event()
        self._pump_thread = threading.Thread(target=self._pump, args=(ready,), daemon=True)
        self._pump_thread.start()
        if not ready.wait(self.startup_timeout_s) or not self.address:
            output = "\n  ".join(self._output)
            self.stop()
            raise RuntimeError(
                f"{self.binary} did not report its address within {self.startup_timeout_s:g} s; its output:\n  {output}"
            )
        return self

    def _pump(self, ready: threading.Event) -> None:
        assert self._process is not None and self._process.stdout is not None
        for line in self._process.stdout:
            line = line.rstrip("\n")
            self._output.append(line)
            if not ready.is_set() and line.startswith(_READY):
                self.port = int(line[len(_READY) :].rsplit(":", 1)[1])
                self.address = f"127.0.0.1:{self.port}"
                ready.set()
        ready.set()  # the server exited before it was ready

    @property
    def running(self) -> bool:
        return self._process is not None and self._process.poll() is None

    def output(self) -> list[str]:
        """The server's last lines of output."""
        return list(self._output)

    def stop(self, grace_s: float = 5.0) -> int | None:
        """SIGTERM, then SIGKILL after ``grace_s``; the exit status."""
        process, self._process = self._process, None
        if process is None:
            return None
        if process.poll() is None:
            os.killpg(process.pid, signal.SIGTERM)
            try:
                process.wait(grace_s)
            except subprocess.TimeoutExpired:
                os.killpg(process.pid, signal.SIGKILL)
                process.wait()
        if self._pump_thread is not None:
            self._pump_thread.join(grace_s)
            self._pump_thread = None
        if process.stdout is not None:
            process.stdout.close()
        return process.returncode

    def __enter__(self) -> "LocalServer":
        return self.start()

    def __exit__(self, *exc: object) -> None:
        self.stop()

    def __del__(self) -> None:
        # getattr: __init__ may have raised (no binary, bad threads) before _process was set.
        process = getattr(self, "_process", None)
        if process is not None and process.poll() is None:
            self.stop(grace_s=1.0)

