"""Exceptions: one class per gRPC status code, all subclasses of :class:`slithers.Error`.

The service's codes (proto/slithers/v1/planner.proto, "Status codes"):

=========================  ===========================================================
class                      when
=========================  ===========================================================
``InvalidArgument``        a bad field (the message names it); also a bad local input
``NotFound``               unknown robot; a path or model file that does not exist
``FailedPrecondition``     changing a built-in model
``ResourceExhausted``      path over the server's limit, too many concurrent plans
``DeadlineExceeded``       the call's deadline (``timeout``) passed
``Cancelled``              the call was cancelled
``Unavailable``            server unreachable, shutting down, or a failed TLS handshake
``Unauthenticated``        missing or unknown bearer token
``PermissionDenied``       a read-only token on PutRobot/DeleteRobot
``Internal``               a broken invariant on the server (a server bug)
=========================  ===========================================================

The other canonical codes have their classes too (``Unknown``, ``AlreadyExists``, ``Aborted``,
``OutOfRange``, ``Unimplemented``, ``DataLoss``).

Every exception carries the server's message (``str(e)`` and ``e.message``), the code
(``e.code``, a :class:`grpc.StatusCode`) and, for errors of a call, the replica that answered
(``e.replica``, from the ``x-slithers-replica`` metadata, ``""`` when unknown).
"""

from __future__ import annotations

from typing import Dict, Type

import grpc

__all__ = [
    "Error", "Cancelled", "Unknown", "InvalidArgument", "DeadlineExceeded", "NotFound", "AlreadyExists",
    "PermissionDenied", "ResourceExhausted", "FailedPrecondition", "Aborted", "OutOfRange", "Unimplemented",
    "Internal", "Unavailable", "DataLoss", "Unauthenticated", "error_class",
]


class Error(Exception):
    """Base of every error of the slithers client.

    Attributes:
        code: the gRPC status code (``grpc.StatusCode``).
        message: the server's message (names the offending field for INVALID_ARGUMENT).
        replica: the replica that answered (``x-slithers-replica``), ``""`` when unknown or local.
    """

    code: grpc.StatusCode = grpc.StatusCode.UNKNOWN

    def __init__(self, message: str, *, replica: str = "") -> None:
        super().__init__(message)
        self.message = message
        self.replica = replica

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self.message!r})"


class Cancelled(Error):
    """CANCELLED: the call was cancelled (by the client or the server)."""
    code = grpc.StatusCode.CANCELLED


class Unknown(Error):
    """UNKNOWN: an error the server did not classify."""
    code = grpc.StatusCode.UNKNOWN


class InvalidArgument(Error):
    """INVALID_ARGUMENT: a bad field; the message names it and gives expected vs got."""
    code = grpc.StatusCode.INVALID_ARGUMENT


class DeadlineExceeded(Error):
    """DEADLINE_EXCEEDED: the call's deadline passed (client ``timeout`` or the server's ceiling)."""
    code = grpc.StatusCode.DEADLINE_EXCEEDED


class NotFound(Error):
    """NOT_FOUND: unknown robot (or a local file that does not exist)."""
    code = grpc.StatusCode.NOT_FOUND


class AlreadyExists(Error):
    """ALREADY_EXISTS."""
    code = grpc.StatusCode.ALREADY_EXISTS


class PermissionDenied(Error):
    """PERMISSION_DENIED: the token may not do this (e.g. a read token on PutRobot)."""
    code = grpc.StatusCode.PERMISSION_DENIED


class ResourceExhausted(Error):
    """RESOURCE_EXHAUSTED: path over the server's limit, too many concurrent plans, message too big."""
    code = grpc.StatusCode.RESOURCE_EXHAUSTED


class FailedPrecondition(Error):
    """FAILED_PRECONDITION: wrong state, e.g. replacing or deleting a built-in model."""
    code = grpc.StatusCode.FAILED_PRECONDITION


class Aborted(Error):
    """ABORTED."""
    code = grpc.StatusCode.ABORTED


class OutOfRange(Error):
    """OUT_OF_RANGE."""
    code = grpc.StatusCode.OUT_OF_RANGE


class Unimplemented(Error):
    """UNIMPLEMENTED: the server does not offer this call."""
    code = grpc.StatusCode.UNIMPLEMENTED


class Internal(Error):
    """INTERNAL: a broken invariant on the server (a server bug)."""
    code = grpc.StatusCode.INTERNAL


class Unavailable(Error):
    """UNAVAILABLE: server unreachable or shutting down; also a failed TLS handshake."""
    code = grpc.StatusCode.UNAVAILABLE


class DataLoss(Error):
    """DATA_LOSS."""
    code = grpc.StatusCode.DATA_LOSS


class Unauthenticated(Error):
    """UNAUTHENTICATED: no bearer token, or an unknown one."""
    code = grpc.StatusCode.UNAUTHENTICATED


_BY_CODE: Dict[grpc.StatusCode, Type[Error]] = {
    cls.code: cls
    for cls in (Cancelled, Unknown, InvalidArgument, DeadlineExceeded, NotFound, AlreadyExists, PermissionDenied,
                ResourceExhausted, FailedPrecondition, Aborted, OutOfRange, Unimplemented, Internal, Unavailable,
                DataLoss, Unauthenticated)
}


def error_class(code: grpc.StatusCode) -> Type[Error]:
    """The exception class of a gRPC status code (``Unknown`` for codes without one, e.g. OK)."""
    return _BY_CODE.get(code, Unknown)


def from_rpc_error(e: grpc.RpcError) -> Error:
    """The slithers exception for a failed call (``e`` is a grpc.Call as well as an RpcError)."""
    code = e.code() if hasattr(e, "code") else grpc.StatusCode.UNKNOWN
    details = e.details() if hasattr(e, "details") else None
    message = details or (code.name if code is not None else str(e))
    replica = ""
    try:
        for k, v in (e.initial_metadata() or ()):  # type: ignore[attr-defined]
            if k == "x-slithers-replica":
                replica = v
    except Exception:  # noqa: BLE001 - metadata is a nicety; the status is what matters
        pass
    cls = error_class(code) if code is not None else Unknown
    return cls(message, replica=replica)
