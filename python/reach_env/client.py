"""A connection to one reach-server: credentials, deadlines and error translation.

Every call carries a deadline, so a hung or lost server raises ReachDeadlineExceeded or
ReachUnavailable instead of blocking. The rules are those of reach-agent (docs/remote.md):
plaintext only to loopback unless ``insecure=True``; TLS with ``tls_ca`` (and ``tls_cert`` +
``tls_key`` for servers that verify clients); the token as ``authorization: Bearer <token>``.
"""
from __future__ import annotations

import ipaddress
import os
from pathlib import Path
from typing import Any, Callable, TypeVar

import grpc

from reach_env._proto import reach_pb2 as pb
from reach_env._proto import reach_pb2_grpc as pb_grpc
from reach_env.errors import from_rpc_error

# As common/include/reach/common/rpc_settings.h: replies up to 129 MiB (the largest camera
# frame), keepalive pings every 30 s with a 10 s timeout, which the server permits.
_CHANNEL_OPTIONS = [
    ("grpc.max_receive_message_length", 129 << 20),
    ("grpc.max_send_message_length", 4 << 20),
    ("grpc.keepalive_time_ms", 30000),
    ("grpc.keepalive_timeout_ms", 10000),
    ("grpc.keepalive_permit_without_calls", 1),
    ("grpc.http2.max_pings_without_data", 0),
]
_MIN_TOKEN_CHARS = 16

Reply = TypeVar("Reply")


def is_loopback(server: str) -> bool:
    """Whether ``host:port`` names this machine (127.0.0.0/8, ::1, localhost, unix sockets)."""
    if server.startswith("unix:"):
        return True
    host = server.rsplit(":", 1)[0] if ":" in server else server
    host = host.strip("[]")
    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False


def _read(path: str | os.PathLike[str], what: str) -> bytes:
    try:
        return Path(path).read_bytes()
    except OSError as e:
        raise ValueError(f"{what} {os.fspath(path)!r}: {e.strerror}") from e


def load_token(token: str | None, token_file: str | os.PathLike[str] | None) -> str | None:
    """The token to send: ``token``, else ``token_file``'s content, else $REACH_TOKEN, else None."""
    if token is not None and token_file is not None:
        raise ValueError("give token or token_file, not both")
    if token_file is not None:
        token = _read(token_file, "token_file").decode("ascii", errors="replace").rstrip()
    elif token is None:
        token = os.environ.get("REACH_TOKEN") or None
    if token is None:
        return None
    if len(token) < _MIN_TOKEN_CHARS or not all(33 <= ord(c) <= 126 for c in token):
        raise ValueError(
            f"the token must be at least {_MIN_TOKEN_CHARS} printable ASCII characters without "
            "spaces (as reach-server requires)"
        )
    return token


class ReachClient:
    """Calls of the ReachSim service on one server."""

    def __init__(
        self,
        server: str = "127.0.0.1:50051",
        *,
        token: str | None = None,
        token_file: str | os.PathLike[str] | None = None,
        tls_ca: str | os.PathLike[str] | None = None,
        tls_cert: str | os.PathLike[str] | None = None,
        tls_key: str | os.PathLike[str] | None = None,
        tls_server_name: str | None = None,
        insecure: bool = False,
        deadline_s: float = 10.0,
        create_deadline_s: float = 30.0,
    ) -> None:
        if not isinstance(server, str) or not server:
            raise ValueError(f"server must be 'host:port', got {server!r}")
        for name, value in (("deadline_s", deadline_s), ("create_deadline_s", create_deadline_s)):
            if not (isinstance(value, (int, float)) and 0 < value <= 3600):
                raise ValueError(f"{name} must be in (0, 3600] seconds, got {value!r}")
        if (tls_cert is None) != (tls_key is None):
            raise ValueError("tls_cert and tls_key go together (the client certificate and its key)")
        if tls_ca is None and (tls_cert is not None or tls_server_name is not None):
            raise ValueError("tls_cert, tls_key and tls_server_name need tls_ca (TLS)")
        if tls_ca is None and not insecure and not is_loopback(server):
            raise ValueError(
                f"refusing plaintext to {server}, which is not loopback: give tls_ca (see "
                "docs/remote.md), or insecure=True on a network you trust completely"
            )
        self.server = server
        self.deadline_s = float(deadline_s)
        self.create_deadline_s = float(create_deadline_s)
        token = load_token(token, token_file)
        self._metadata = (("authorization", f"Bearer {token}"),) if token else ()
        options = list(_CHANNEL_OPTIONS)
        if tls_ca is None:
            self._channel = grpc.insecure_channel(server, options=options)
        else:
            creds = grpc.ssl_channel_credentials(
                root_certificates=_read(tls_ca, "tls_ca"),
                private_key=_read(tls_key, "tls_key") if tls_key is not None else None,
                certificate_chain=_read(tls_cert, "tls_cert") if tls_cert is not None else None,
            )
            if tls_server_name:
                options.append(("grpc.ssl_target_name_override", tls_server_name))
            self._channel = grpc.secure_channel(server, creds, options=options)
        self._stub = pb_grpc.ReachSimStub(self._channel)

    def _call(self, rpc: str, request: Any, deadline_s: float | None = None) -> Any:
        method: Callable[..., Any] = getattr(self._stub, rpc)
        try:
            return method(request, timeout=deadline_s or self.deadline_s, metadata=self._metadata)
        except grpc.RpcError as e:
            raise from_rpc_error(e, rpc, self.server) from None

    def spec(self) -> pb.Spec:
        return self._call("GetSpec", pb.GetSpecRequest(), self.create_deadline_s)

    def create_session(self, seed: int, options: pb.SessionOptions) -> str:
        request = pb.CreateSessionRequest(seed=seed, options=options)
        return self._call("CreateSession", request, self.create_deadline_s).session_id

    def close_session(self, session_id: str) -> None:
        self._call("CloseSession", pb.CloseSessionRequest(session_id=session_id))

    def batch_step(self, items: list[pb.BatchItem]) -> list[pb.BatchItemResult]:
        return list(self._call("BatchStep", pb.BatchStepRequest(items=items)).results)

    def camera(self, request: pb.CameraRequest) -> pb.CameraResponse:
        return self._call("Camera", request)

    def close(self) -> None:
        self._channel.close()

    def __enter__(self) -> "ReachClient":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
