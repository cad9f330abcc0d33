"""Exceptions of reach_env: each names the call, the server and what to fix.

A failed RPC becomes a ``ReachError`` subclass that also derives from the matching built-in
exception (``ValueError`` for INVALID_ARGUMENT, ``ConnectionError`` for UNAVAILABLE, ...), so
callers may catch either. The server's own message is passed on unchanged.
"""
from __future__ import annotations

import grpc


class ReachError(RuntimeError):
    """A call to reach-server failed."""

    def __init__(self, message: str, code: grpc.StatusCode | None = None, details: str = "") -> None:
        super().__init__(message)
        self.code = code
        self.details = details


class ReachInvalidArgument(ReachError, ValueError):
    """The server refused a request's values (INVALID_ARGUMENT, OUT_OF_RANGE)."""


class ReachNotFound(ReachError, LookupError):
    """The session is unknown to the server: closed, expired while idle, or the server restarted."""


class ReachUnauthenticated(ReachError, PermissionError):
    """The server wants a token (or another one)."""


class ReachUnavailable(ReachError, ConnectionError):
    """The server cannot be reached (not running, wrong address, TLS handshake failed)."""


class ReachDeadlineExceeded(ReachError, TimeoutError):
    """The server did not answer within the call's deadline."""


class ReachResourceExhausted(ReachError):
    """The server is at its session limit or the message is too large."""


class ReachFailedPrecondition(ReachError):
    """The call is not valid in the session's state (e.g. Execute before the first Reset)."""


_BY_CODE: dict[grpc.StatusCode, type[ReachError]] = {
    grpc.StatusCode.INVALID_ARGUMENT: ReachInvalidArgument,
    grpc.StatusCode.OUT_OF_RANGE: ReachInvalidArgument,
    grpc.StatusCode.NOT_FOUND: ReachNotFound,
    grpc.StatusCode.UNAUTHENTICATED: ReachUnauthenticated,
    grpc.StatusCode.PERMISSION_DENIED: ReachUnauthenticated,
    grpc.StatusCode.UNAVAILABLE: ReachUnavailable,
    grpc.StatusCode.DEADLINE_EXCEEDED: ReachDeadlineExceeded,
    grpc.StatusCode.RESOURCE_EXHAUSTED: ReachResourceExhausted,
    grpc.StatusCode.FAILED_PRECONDITION: ReachFailedPrecondition,
}

_HINTS: dict[grpc.StatusCode, str] = {
    grpc.StatusCode.UNAVAILABLE: (
        " (is reach-server running at that address? reach_env.LocalServer() starts one; "
        "for TLS check tls_ca, tls_server_name and the client certificate)"
    ),
    grpc.StatusCode.UNAUTHENTICATED: " (pass token= or token_file=, or set REACH_TOKEN)",
    grpc.StatusCode.NOT_FOUND: (
        " (the session expired after the server's idle timeout, was closed, or the server "
        "restarted: reset() starts over in a new session)"
    ),
    grpc.StatusCode.DEADLINE_EXCEEDED: " (the server is hung or overloaded; raise deadline_s if it is only slow)",
}


def from_rpc_error(error: grpc.RpcError, rpc: str, server: str) -> ReachError:
    """The ReachError for a failed call of ``rpc`` on ``server``."""
    code = error.code() if hasattr(error, "code") else grpc.StatusCode.UNKNOWN
    details = (error.details() if hasattr(error, "details") else str(error)) or ""
    message = f"{rpc} on {server}: {code.name}: {details}{_HINTS.get(code, '')}"
    return _BY_CODE.get(code, ReachError)(message, code, details)
