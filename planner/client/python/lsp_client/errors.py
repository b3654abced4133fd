"""The exceptions of the client: one per JSON-RPC error code of lsp-plannerd, and the transport's."""

from __future__ import annotations

from typing import Any, Dict, Optional, Type

# Wire codes (planner/rpc/README.md): the -327xx/-326xx ones are JSON-RPC 2.0's, the -320xx ours.
PARSE_ERROR = -32700
INVALID_REQUEST = -32600
METHOD_NOT_FOUND = -32601
INVALID_PARAMS = -32602
INTERNAL_ERROR = -32603
DEADLINE_EXCEEDED = -32000
NOT_READY = -32001
CANCELLED = -32002
RELOAD_FAILED = -32003
SERVER_BUSY = -32004


class LspError(Exception):
    """Base of every error this package raises (except DaemonNotRunning, a ConnectionError)."""


class RpcError(LspError):
    """The daemon answered with a JSON-RPC error.

    code: the JSON-RPC code; message: the daemon's message; field: the request field it names (for
    invalid params, e.g. "target.object[2]"), else None; data: the error's whole "data" member.
    """

    def __init__(self, code: int, message: str, data: Any = None) -> None:
        self.code = code
        self.message = message
        self.data = data
        self.field: Optional[str] = data.get("field") if isinstance(data, dict) else None
        super().__init__(f"{message} (JSON-RPC error {code})")


class InvalidRequest(RpcError):
    """The daemon could not read the request (-32700 parse error or -32600 invalid request)."""


class MethodNotFound(RpcError):
    """The daemon has no such method (-32601); an older daemon lacks a newer method."""


class InvalidParams(RpcError):
    """A parameter is missing, of the wrong type or out of range (-32602); `field` names it."""


class InternalError(RpcError):
    """A failure on the daemon's side (-32603)."""


class DeadlineExceeded(RpcError):
    """The request's deadline passed before it finished (-32000)."""


class NotReady(RpcError):
    """What the method needs is not loaded (-32001)."""


class Cancelled(RpcError):
    """The daemon abandoned the request (-32002): it is shutting down."""


class ReloadFailed(RpcError):
    """The reload failed (-32003); the daemon still serves the previous state."""


class ServerBusy(RpcError):
    """Too many connections (-32004); try again later."""


class ProtocolError(LspError):
    """The daemon's reply is not what JSON-RPC 2.0 and the method promise (a bug on one side)."""


class DaemonNotRunning(ConnectionError):
    """No daemon accepts connections at the socket path (missing file, refused, not a socket)."""

    def __init__(self, socket_path: str, reason: str) -> None:
        self.socket_path = socket_path
        super().__init__(
            f"no lsp-plannerd at {socket_path}: {reason} (start it with "
            f"lsp-plannerd --store DIR --domains DIR --socket {socket_path})"
        )


_BY_CODE: Dict[int, Type[RpcError]] = {
    PARSE_ERROR: InvalidRequest,
    INVALID_REQUEST: InvalidRequest,
    METHOD_NOT_FOUND: MethodNotFound,
    INVALID_PARAMS: InvalidParams,
    INTERNAL_ERROR: InternalError,
    DEADLINE_EXCEEDED: DeadlineExceeded,
    NOT_READY: NotReady,
    CANCELLED: Cancelled,
    RELOAD_FAILED: ReloadFailed,
    SERVER_BUSY: ServerBusy,
}


def error_from_reply(error: Any) -> RpcError:
    """The exception for a reply's "error" member."""
    if not isinstance(error, dict) or not isinstance(error.get("code"), int):
        raise ProtocolError(f"malformed JSON-RPC error object: {error!r}")
    code = error["code"]
    message = str(error.get("message", ""))
    return _BY_CODE.get(code, RpcError)(code, message, error.get("data"))
