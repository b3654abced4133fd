"""lsp_client: a Python client for lsp-plannerd, the Logic-Skill Programming planner daemon.

    from lsp_client import Client, Pose
    with Client("/tmp/lsp.sock") as c:
        r = c.plan("npm", Pose(0.55, 0.15, 0.06, 1.5708, 0, 0), solutions=2)
"""

from .client import Client, configuration_json
from .errors import (
    Cancelled,
    DaemonNotRunning,
    DeadlineExceeded,
    InternalError,
    InvalidParams,
    InvalidRequest,
    LspError,
    MethodNotFound,
    NotReady,
    ProtocolError,
    ReloadFailed,
    RpcError,
    ServerBusy,
)
from .types import (
    Bound,
    Configuration,
    DomainInfo,
    Explanation,
    Fact,
    FamilyReport,
    PlanResult,
    PlanStats,
    Pose,
    Progress,
    ReloadResult,
    SkillInfo,
    Solution,
    Status,
    Step,
    SymbolicStart,
    ToolPose,
    VerifyResult,
    VerifyStep,
)

__version__ = "0.1.0"
__all__ = [
    "Bound",
    "Cancelled",
    "Client",
    "Configuration",
    "DaemonNotRunning",
    "DeadlineExceeded",
    "DomainInfo",
    "Explanation",
    "Fact",
    "FamilyReport",
    "InternalError",
    "InvalidParams",
    "InvalidRequest",
    "LspError",
    "MethodNotFound",
    "NotReady",
    "PlanResult",
    "PlanStats",
    "Pose",
    "Progress",
    "ProtocolError",
    "ReloadFailed",
    "ReloadResult",
    "RpcError",
    "ServerBusy",
    "SkillInfo",
    "Solution",
    "Status",
    "Step",
    "SymbolicStart",
    "ToolPose",
    "VerifyResult",
    "VerifyStep",
    "configuration_json",
]
