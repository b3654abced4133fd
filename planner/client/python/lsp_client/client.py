"""A blocking JSON-RPC 2.0 client for lsp-plannerd over its Unix socket (one JSON object per line).

One Client is one connection; the daemon answers its requests one at a time, in order. Use one Client
per thread (open more for parallel requests).
"""

from __future__ import annotations

import errno
import json
import os
import socket
from typing import Any, Callable, Dict, Iterator, List, Mapping, Optional, Sequence, Union

from .errors import DaemonNotRunning, ProtocolError, error_from_reply
from .types import (
    Configuration,
    DomainInfo,
    ExecuteResult,
    Pose,
    PlanResult,
    Progress,
    ReloadResult,
    SkillInfo,
    Solution,
    Status,
    ToolPose,
    VerifyResult,
    pose_list,
)

SOCKET_ENV = "LSP_PLANNERD_SOCKET"
PoseLike = Union[Pose, ToolPose, Sequence[Optional[float]]]
ConfigurationLike = Union[Configuration, Pose, Mapping[str, PoseLike]]
ProgressCallback = Callable[[Progress], None]

_PARTS = {"object": 6, "end_effector": 6, "tool": 3}


def configuration_json(value: ConfigurationLike, what: str) -> Dict[str, List[Optional[float]]]:
    """A configuration for a request: a Configuration, a Pose (the object alone) or a mapping of parts
    (object, end_effector, tool) to poses or number lists; None entries leave a target entry unscored."""
    if isinstance(value, Pose):
        return {"object": value.to_list()}
    if isinstance(value, Configuration):
        out: Dict[str, List[Optional[float]]] = {"object": value.object.to_list(), "end_effector": value.end_effector.to_list()}
        if value.tool is not None:
            out["tool"] = value.tool.to_list()
        return out
    if not isinstance(value, Mapping):
        raise TypeError(f"{what}: expected a Configuration, a Pose or a mapping of parts, got {type(value).__name__}")
    out = {}
    for part, pose in value.items():
        if part not in _PARTS:
            raise ValueError(f"{what}.{part}: unknown part; allowed: {', '.join(_PARTS)}")
        if pose is not None:
            out[part] = pose_list(pose, _PARTS[part], f"{what}.{part}")
    return out


class Client:
    """A connection to lsp-plannerd.

    socket_path: the daemon's socket (default: $LSP_PLANNERD_SOCKET); timeout_s: limit on each send and
    each wait for a reply, s (None waits forever). Raises DaemonNotRunning (a ConnectionError naming the
    path) when nothing listens there. Use as a context manager, or call close().
    """

    def __init__(self, socket_path: Optional[str] = None, timeout_s: Optional[float] = 120.0) -> None:
        path = socket_path if socket_path is not None else os.environ.get(SOCKET_ENV)
        if not path:
            raise ValueError(f"socket_path: not given and ${SOCKET_ENV} is not set")
        self.socket_path = str(path)
        self._sock = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
        self._sock.settimeout(timeout_s)
        try:
            self._sock.connect(self.socket_path)
        except FileNotFoundError:
            self._sock.close()
            raise DaemonNotRunning(self.socket_path, "no such file") from None
        except OSError as e:
            self._sock.close()
            reason = {
                errno.ECONNREFUSED: "connection refused (a stale socket or not a socket)",
                errno.ENOTSOCK: "not a socket",
                errno.EACCES: "permission denied (the socket is mode 0600: run as the daemon's user)",
            }.get(e.errno or 0, os.strerror(e.errno) if e.errno else str(e))
            raise DaemonNotRunning(self.socket_path, reason) from None
        self._buffer = b""
        self._next_id = 1

    # ---- connection ---------------------------------------------------------------------------

    def close(self) -> None:
        self._sock.close()

    def __enter__(self) -> "Client":
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()

    def _read_message(self) -> Any:
        while b"\n" not in self._buffer:
            try:
                chunk = self._sock.recv(65536)
            except socket.timeout:
                raise TimeoutError(f"no reply from lsp-plannerd at {self.socket_path} in time") from None
            if not chunk:
                raise ConnectionError(f"lsp-plannerd at {self.socket_path} closed the connection")
            self._buffer += chunk
        line, self._buffer = self._buffer.split(b"\n", 1)
        try:
            return json.loads(line.decode("utf-8"))
        except (UnicodeDecodeError, json.JSONDecodeError) as e:
            raise ProtocolError(f"reply is not JSON: {line[:200]!r}") from e

    def _send(self, method: str, params: Mapping[str, Any]) -> int:
        rid = self._next_id
        self._next_id += 1
        line = json.dumps({"jsonrpc": "2.0", "id": rid, "method": method, "params": dict(params)}, allow_nan=False)
        self._sock.sendall(line.encode("utf-8") + b"\n")
        return rid

    def _messages(self, rid: int) -> Iterator[Dict[str, Any]]:
        """Notifications for request `rid`, then its reply (last): raises on an error reply."""
        while True:
            msg = self._read_message()
            if not isinstance(msg, dict):
                raise ProtocolError(f"expected a JSON object, got {msg!r}")
            if "id" not in msg:  # a notification
                params = msg.get("params")
                if isinstance(params, dict) and params.get("id") == rid:
                    yield msg
                continue
            if msg["id"] == rid or (msg["id"] is None and "error" in msg):
                if "error" in msg:
                    raise error_from_reply(msg["error"])
                if "result" not in msg:
                    raise ProtocolError(f"reply without result or error: {msg!r}")
                yield msg
                return
            # a reply to an abandoned earlier request: skip it

    def call(self, method: str, params: Optional[Mapping[str, Any]] = None,
             on_notification: Optional[Callable[[Dict[str, Any]], None]] = None) -> Any:
        """Sends one request and returns its result; notifications about it go to on_notification.
        Raises an RpcError subclass for an error reply (its code, message and field)."""
        rid = self._send(method, params or {})
        for msg in self._messages(rid):
            if "id" in msg:
                return msg["result"]
            if on_notification is not None:
                on_notification(msg)
        raise ProtocolError("no reply")  # unreachable: _messages ends with the reply or raises

    # ---- methods --------------------------------------------------------------------------------

    @staticmethod
    def plan_params(domain: str, target: ConfigurationLike, *, initial: Optional[ConfigurationLike] = None,
                    symbolic_init: Optional[Sequence[str]] = None, symbolic_goal: Optional[Sequence[str]] = None,
                    mode: Optional[str] = None, solutions: Optional[int] = None, max_iterations: Optional[int] = None,
                    seed: Optional[int] = None, deadline_ms: Optional[float] = None, optimizer: Optional[str] = None,
                    lambda_: Optional[float] = None, verify: Optional[bool] = None, converge: Optional[bool] = None,
                    explain: Optional[bool] = None, options: Optional[Mapping[str, Any]] = None) -> Dict[str, Any]:
        """The `plan` request's params (see plan())."""
        p: Dict[str, Any] = {"domain": domain, "target": configuration_json(target, "target")}
        if initial is not None:
            p["initial"] = configuration_json(initial, "initial")
        named = {"symbolic_init": None if symbolic_init is None else list(symbolic_init),
                 "symbolic_goal": None if symbolic_goal is None else list(symbolic_goal),
                 "mode": mode, "solutions": solutions, "max_iterations": max_iterations, "seed": seed,
                 "deadline_ms": deadline_ms, "optimizer": optimizer, "lambda": lambda_, "verify": verify,
                 "converge": converge, "explain": explain}
        p.update({k: v for k, v in named.items() if v is not None})
        p.update(options or {})
        return p

    def plan(self, domain: str, target: ConfigurationLike, *, progress: Optional[ProgressCallback] = None,
             **kwargs: Any) -> PlanResult:
        """Plans in `domain` to `target` (a Pose for the object, or parts object/end_effector/tool; None
        entries are not scored). Keyword arguments: initial (the start's poses; without symbolic_init the
        daemon derives the symbolic start from them), symbolic_init, symbolic_goal, mode ("lsp"/"stap"),
        solutions, max_iterations, seed, deadline_ms, optimizer, lambda_, verify, converge, explain (always
        explain; without it only a plan with no solution does), options (further raw params).
        progress: called with each Progress (a new or improved solution) as the daemon reports it."""
        params = self.plan_params(domain, target, **kwargs)
        if progress is not None:
            params["progress"] = True

        def relay(msg: Dict[str, Any]) -> None:
            if progress is not None and msg.get("method") == "plan.progress":
                progress(Progress.from_json(msg["params"]))

        return PlanResult.from_json(self.call("plan", params, relay))

    def plan_iter(self, domain: str, target: ConfigurationLike, **kwargs: Any) -> Iterator[Union[Progress, PlanResult]]:
        """Like plan() with progress: yields each Progress as it arrives, then the PlanResult (last)."""
        params = self.plan_params(domain, target, **kwargs)
        params["progress"] = True
        rid = self._send("plan", params)
        for msg in self._messages(rid):
            if "id" in msg:
                yield PlanResult.from_json(msg["result"])
            elif msg.get("method") == "plan.progress":
                yield Progress.from_json(msg["params"])

    def verify(self, domain: str, target: ConfigurationLike, solution: Solution, *, initial: Optional[ConfigurationLike] = None,
               steps: Optional[int] = None, observation_noise: Optional[float] = None, disturbance_step: Optional[int] = None,
               disturbance_m: Optional[float] = None, seed: Optional[int] = None) -> VerifyResult:
        """Rolls the skill policies out along `solution` (as plan() returned it for the same domain,
        target and initial): per step success and residual, and the executed final error.
        observation_noise: std of the observation noise (skill units); disturbance_m: a push of the
        object at step disturbance_step, m."""
        p: Dict[str, Any] = {"domain": domain, "target": configuration_json(target, "target"),
                             "actions": solution.actions, "z": solution.z}
        if initial is not None:
            p["initial"] = configuration_json(initial, "initial")
        named = {"steps": steps, "observation_noise": observation_noise, "disturbance_step": disturbance_step,
                 "disturbance_m": disturbance_m, "seed": seed}
        p.update({k: v for k, v in named.items() if v is not None})
        return VerifyResult.from_json(self.call("verify", p))

    def execute(self, domain: str, target: ConfigurationLike, *, solution: int = 1, initial: Optional[ConfigurationLike] = None,
                friction_scale: Optional[float] = None, mass_scale: Optional[float] = None, observation_noise: Optional[float] = None,
                disturbance_force: Optional[Sequence[float]] = None, disturbance_start_s: float = 1.0, disturbance_duration_s: float = 0.5,
                perturbation_seed: Optional[int] = None, replan: Optional[int] = None, horizon_s: Optional[float] = None,
                samples: bool = True, **plan_options: Any) -> ExecuteResult:
        """Plans (as plan() with plan_options: solutions, seed, max_iterations, deadline_ms, ...) and runs
        solution number `solution` (1 = best) closed-loop in the daemon's MuJoCo scene. Model mismatch:
        friction_scale and mass_scale (factors); observation_noise (std, skill units); an external force
        disturbance_force = (fx, fy, fz) N on the object from disturbance_start_s for disturbance_duration_s;
        replan: new plans adopted at most when the world is off the plan after a step (attempts that find none do not count); horizon_s: time limit of a step."""
        p = self.plan_params(domain, target, initial=initial, **plan_options)
        named = {"solution": solution, "friction_scale": friction_scale, "mass_scale": mass_scale,
                 "observation_noise": observation_noise, "perturbation_seed": perturbation_seed, "replan": replan,
                 "horizon_s": horizon_s, "samples": samples}
        p.update({k: v for k, v in named.items() if v is not None})
        if disturbance_force is not None:
            force = [float(f) for f in disturbance_force]
            if len(force) != 3:
                raise ValueError(f"disturbance_force: expected (fx, fy, fz) in N, got {disturbance_force!r}")
            p["disturbance"] = {"force": force, "start_s": disturbance_start_s, "duration_s": disturbance_duration_s}
        return ExecuteResult.from_json(self.call("execute", p))

    def skills(self, name: Optional[str] = None) -> List[SkillInfo]:
        """The loaded skill models (or the one named)."""
        r = self.call("skills", {} if name is None else {"name": name})
        return [SkillInfo(str(s["name"]), str(s.get("file", "")), s.get("metadata", {}), s.get("tensors", {})) for s in r["skills"]]

    def domains(self, name: Optional[str] = None) -> List[DomainInfo]:
        """The loaded domains (or the one named)."""
        r = self.call("domains", {} if name is None else {"name": name})
        return [DomainInfo.from_json(d) for d in r["domains"]]

    def status(self) -> Status:
        """The daemon's counters, latency percentiles and reloads."""
        return Status.from_json(self.call("status"))

    def reload(self) -> ReloadResult:
        """Reloads the store and the domains (raises ReloadFailed, keeping the old state, if that fails)."""
        r = self.call("reload")
        return ReloadResult(int(r["generation"]), [str(s) for s in r.get("skills", [])], [str(d) for d in r.get("domains", [])],
                            [str(s) for s in r.get("skipped", [])])
