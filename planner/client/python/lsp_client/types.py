"""What the daemon's methods return, as dataclasses. Lengths are in m, angles in rad.

Every result keeps the daemon's JSON in `raw`, so fields this version does not model stay reachable.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Dict, List, Optional, Sequence

from .errors import ProtocolError


def _opt_float(value: Any) -> Optional[float]:
    return None if value is None else float(value)


def _floats(value: Any, n: int, what: str) -> List[float]:
    if not isinstance(value, list) or len(value) != n:
        raise ProtocolError(f"{what}: expected {n} numbers, got {value!r}")
    return [float(v) for v in value]


@dataclass(frozen=True)
class Pose:
    """An SE(3) pose: position (m) and roll-pitch-yaw (rad), R = Rz(yaw) Ry(pitch) Rx(roll)."""

    x: float
    y: float
    z: float
    roll: float = 0.0
    pitch: float = 0.0
    yaw: float = 0.0

    @classmethod
    def from_json(cls, value: Any, what: str = "pose") -> "Pose":
        return cls(*_floats(value, 6, what))

    def to_list(self) -> List[float]:
        return [self.x, self.y, self.z, self.roll, self.pitch, self.yaw]


@dataclass(frozen=True)
class ToolPose:
    """The hook's pose on the table (PM): position (m) and yaw (rad)."""

    x: float
    y: float
    yaw: float = 0.0

    @classmethod
    def from_json(cls, value: Any, what: str = "tool") -> "ToolPose":
        return cls(*_floats(value, 3, what))

    def to_list(self) -> List[float]:
        return [self.x, self.y, self.yaw]


@dataclass(frozen=True)
class Configuration:
    """A long-horizon configuration: the object, the end effector and (PM only) the tool."""

    object: Pose
    end_effector: Pose
    tool: Optional[ToolPose] = None

    @classmethod
    def from_json(cls, value: Any, what: str = "configuration") -> "Configuration":
        if not isinstance(value, dict):
            raise ProtocolError(f"{what}: expected an object, got {value!r}")
        tool = value.get("tool")
        return cls(
            Pose.from_json(value.get("object"), what + ".object"),
            Pose.from_json(value.get("end_effector"), what + ".end_effector"),
            ToolPose.from_json(tool, what + ".tool") if tool is not None else None,
        )


@dataclass(frozen=True)
class Step:
    """One step of a solution: the ground operator, its lifted action, the subgoal it ends in and the
    skill's value V_k there."""

    operator: str
    action: str
    subgoal: Configuration
    value: float


@dataclass(frozen=True)
class Solution:
    """A solved skeleton: its steps, J (objective), the final error to the target (m/rad mixed norm),
    the switch-constraint violation, whether rollouts reached the target (None: not verified) and the
    decision vector `z` that `Client.verify` takes."""

    steps: List[Step]
    objective: float
    final_error: float
    violation: float
    verified: Optional[bool]
    z: List[float]
    raw: Dict[str, Any] = field(repr=False, compare=False)

    @property
    def skeleton(self) -> List[str]:
        return [s.operator for s in self.steps]

    @property
    def actions(self) -> List[str]:
        return [s.action for s in self.steps]

    @property
    def subgoals(self) -> List[Configuration]:
        return [s.subgoal for s in self.steps]

    @classmethod
    def from_json(cls, value: Dict[str, Any], what: str = "solution") -> "Solution":
        try:
            skeleton, actions, subgoals, values = value["skeleton"], value["actions"], value["subgoals"], value["values"]
            if not (len(skeleton) == len(actions) == len(subgoals) == len(values)):
                raise ProtocolError(f"{what}: skeleton, actions, subgoals and values differ in length")
            steps = [
                Step(str(op), str(a), Configuration.from_json(g, f"{what}.subgoals[{i}]"), float(v))
                for i, (op, a, g, v) in enumerate(zip(skeleton, actions, subgoals, values))
            ]
            verified = value.get("verified")
            return cls(
                steps,
                float(value["objective"]),
                float(value["final_error"]),
                float(value["violation"]),
                None if verified is None else bool(verified),
                [float(v) for v in value.get("z", [])],
                value,
            )
        except (KeyError, TypeError, ValueError) as e:
            raise ProtocolError(f"{what}: malformed ({e!r})") from e


@dataclass(frozen=True)
class PlanStats:
    """How the search went: MCTS iterations (or skeletons tried), optimiser runs, skeletons screened
    out, times in ms (first_solution_ms None when nothing was found) and the outcome: solved, timeout,
    iterations_exhausted, tree_exhausted or no_skeleton."""

    iterations: int
    optimizer_calls: int
    screened: int
    elapsed_ms: float
    first_solution_ms: Optional[float]
    status: str
    raw: Dict[str, Any] = field(repr=False, compare=False)

    @classmethod
    def from_json(cls, value: Dict[str, Any]) -> "PlanStats":
        return cls(int(value.get("iterations", 0)), int(value.get("optimizer_calls", 0)), int(value.get("screened", 0)),
                   float(value.get("elapsed_ms", 0.0)), _opt_float(value.get("first_solution_ms")), str(value.get("status", "")), value)


@dataclass(frozen=True)
class Fact:
    """One atom of the symbolic start derived from the poses, whether it holds and why (with numbers)."""

    atom: str
    holds: bool
    reason: str


@dataclass(frozen=True)
class SymbolicStart:
    """The symbolic start the plan used: `source` is "request" (symbolic_init given), "geometry"
    (derived from the poses: see `facts`) or "problem" (the problem file's init)."""

    source: str
    atoms: List[str]
    facts: List[Fact]

    @classmethod
    def from_json(cls, value: Dict[str, Any]) -> "SymbolicStart":
        facts = [Fact(str(f["atom"]), bool(f["holds"]), str(f.get("reason", ""))) for f in value.get("facts", [])]
        return cls(str(value.get("source", "")), [str(a) for a in value.get("atoms", [])], facts)


@dataclass(frozen=True)
class Bound:
    """A number against the range a model allows. kind: "skill_box" (a skill state axis against its
    trained box), "switch_constraint" (value = the violation), "fixed_coordinate" (a final coordinate
    no subgoal moves; lo = hi = the target's), "reach" (a target's distance from the robot base) or
    "nearest" (a target coordinate the nearest configuration reached misses; lo = hi = the value reached);
    `what` names it, `by` is how far value lies outside [lo, hi] (0: on the edge)."""

    kind: str
    what: str
    value: float
    lo: float
    hi: float
    by: float

    @classmethod
    def from_json(cls, value: Dict[str, Any]) -> "Bound":
        return cls(str(value.get("kind", "")), str(value["what"]), float(value["value"]), float(value["lo"]), float(value["hi"]),
                   float(value["by"]))


@dataclass(frozen=True)
class FamilyReport:
    """One skeleton family the planner tried or screened out: its operators, the outcome
    (reached, missed or screened), the cause in words, the numbers behind it and the best final error."""

    skeleton: List[str]
    outcome: str
    reason: str
    final_error: Optional[float]
    bounds: List[Bound]
    raw: Dict[str, Any] = field(repr=False, compare=False)

    @classmethod
    def from_json(cls, value: Dict[str, Any]) -> "FamilyReport":
        return cls([str(s) for s in value.get("skeleton", [])], str(value.get("outcome", "")), str(value.get("reason", "")),
                   _opt_float(value.get("final_error")), [Bound.from_json(b) for b in value.get("bounds", [])], value)


@dataclass(frozen=True)
class Explanation:
    """Why a plan found no (or these) solutions: one sentence, per family the report, target
    coordinates outside every skill's reach, the best final error and the nearest reachable
    configuration found (None when no family was optimised)."""

    summary: str
    families: List[FamilyReport]
    target_bounds: List[Bound]
    best_final_error: Optional[float]
    nearest: Optional[Configuration]
    raw: Dict[str, Any] = field(repr=False, compare=False)

    @classmethod
    def from_json(cls, value: Dict[str, Any]) -> "Explanation":
        nearest = value.get("nearest")
        return cls(str(value.get("summary", "")), [FamilyReport.from_json(f) for f in value.get("families", [])],
                   [Bound.from_json(b) for b in value.get("target_bounds", [])], _opt_float(value.get("best_final_error")),
                   None if nearest is None else Configuration.from_json(nearest, "explanation.nearest"), value)


@dataclass(frozen=True)
class PlanResult:
    """The `plan` reply: solutions best first, search statistics, the symbolic start used and (when
    nothing was found or `explain=True`) the explanation."""

    solutions: List[Solution]
    stats: PlanStats
    symbolic_start: Optional[SymbolicStart]
    explanation: Optional[Explanation]
    raw: Dict[str, Any] = field(repr=False, compare=False)

    @classmethod
    def from_json(cls, value: Any) -> "PlanResult":
        if not isinstance(value, dict) or not isinstance(value.get("solutions"), list):
            raise ProtocolError(f"plan: expected a result with solutions, got {value!r}")
        start = value.get("symbolic_init")
        expl = value.get("explanation")
        return cls(
            [Solution.from_json(s, f"solutions[{i}]") for i, s in enumerate(value["solutions"])],
            PlanStats.from_json(value.get("stats", {})),
            SymbolicStart.from_json(start) if isinstance(start, dict) else None,
            Explanation.from_json(expl) if isinstance(expl, dict) else None,
            value,
        )


@dataclass(frozen=True)
class Progress:
    """A `plan.progress` notification: event ("solution": a skeleton reached the target for the first
    time; "improved": a better objective), time since the plan started (ms) and the solution."""

    event: str
    elapsed_ms: Optional[float]
    solution: Optional[Solution]
    raw: Dict[str, Any] = field(repr=False, compare=False)

    @classmethod
    def from_json(cls, params: Dict[str, Any]) -> "Progress":
        sol = params.get("solution")
        return cls(str(params.get("event", "")), _opt_float(params.get("elapsed_ms")),
                   Solution.from_json(sol, "progress.solution") if isinstance(sol, dict) else None, params)


@dataclass(frozen=True)
class VerifyStep:
    """One step of a verification: the action, its skill, whether its rollout succeeded and the residual."""

    action: str
    skill: str
    success: bool
    residual: float


@dataclass(frozen=True)
class VerifyResult:
    """The `verify` reply: per step the rollout, the executed final error, whether the target was
    reached, and the final error the plan predicted."""

    steps: List[VerifyStep]
    final_error: float
    verified: bool
    planned_final_error: Optional[float]
    raw: Dict[str, Any] = field(repr=False, compare=False)

    @classmethod
    def from_json(cls, value: Any) -> "VerifyResult":
        try:
            steps = [VerifyStep(str(s["action"]), str(s["skill"]), bool(s["success"]), float(s["residual"])) for s in value["steps"]]
            return cls(steps, float(value["final_error"]), bool(value["verified"]), _opt_float(value.get("planned_final_error")), value)
        except (KeyError, TypeError, ValueError) as e:
            raise ProtocolError(f"verify: malformed result ({e!r})") from e


@dataclass(frozen=True)
class ExecutedStep:
    """One plan step run closed-loop in MuJoCo: the action, its skill, whether it ended at its subgoal,
    the residual (skill units), its simulated duration (s) and how far the world was off the plan after it."""

    action: str
    skill: str
    success: bool
    residual: float
    duration_s: float
    off_plan: float


@dataclass(frozen=True)
class Replan:
    """A replan during execution: after which step, how far off the plan the world was, the new actions."""

    after_step: int
    off_plan: float
    actions: List[str]


@dataclass(frozen=True)
class ExecuteResult:
    """The `execute` reply: the plan executed in the physics engine (its steps, replans, the executed
    final error and whether the target was reached, simulated seconds and wall milliseconds), the
    plan it started from, and trajectory samples of object and hand (raw["samples"]) unless turned off."""

    steps: List[ExecutedStep]
    replans: List[Replan]
    final_error: float
    success: bool
    failure: str
    sim_s: float
    wall_ms: float
    plan: Optional[Solution]
    raw: Dict[str, Any] = field(repr=False, compare=False)

    @classmethod
    def from_json(cls, value: Any) -> "ExecuteResult":
        try:
            steps = [ExecutedStep(str(s["action"]), str(s["skill"]), bool(s["success"]), float(s["residual"]), float(s["duration_s"]),
                                  float(s["off_plan"])) for s in value["steps"]]
            replans = [Replan(int(p["after_step"]), float(p["off_plan"]), [str(a) for a in p["actions"]]) for p in value["replans"]]
            plan = Solution.from_json(value["plan"], "plan") if isinstance(value.get("plan"), dict) else None
            return cls(steps, replans, float(value["final_error"]), bool(value["success"]), str(value.get("failure", "")),
                       float(value["sim_s"]), float(value["wall_ms"]), plan, value)
        except (KeyError, TypeError, ValueError) as e:
            raise ProtocolError(f"execute: malformed result ({e!r})") from e


@dataclass(frozen=True)
class SkillInfo:
    """A loaded skill model: name, file, the trainer's metadata and its tensors (dims, ranks, axes)."""

    name: str
    file: str
    metadata: Dict[str, Any]
    tensors: Dict[str, Any]


@dataclass(frozen=True)
class DomainInfo:
    """A loaded domain: name, PDDL predicates and actions, ground operators, objects, the problem's
    initial atoms and the geometry as written in geometry.json (None if absent)."""

    name: str
    predicates: List[str]
    actions: List[str]
    operators: List[str]
    objects: List[str]
    init: List[str]
    geometry: Optional[Dict[str, Any]]
    raw: Dict[str, Any] = field(repr=False, compare=False)

    @classmethod
    def from_json(cls, v: Dict[str, Any]) -> "DomainInfo":
        return cls(
            str(v.get("name", "")),
            [str(p["name"]) for p in v.get("predicates", [])],
            [str(a["name"]) for a in v.get("actions", [])],
            [str(o) for o in v.get("operators", [])],
            [str(o) for o in v.get("objects", [])],
            [str(a) for a in v.get("init", [])],
            v.get("geometry"),
            v,
        )


@dataclass(frozen=True)
class Status:
    """The daemon's `status`: uptime (s), requests and errors served, worker threads, open connections,
    its pid, latency percentiles (ms) and reload counts."""

    uptime_s: float
    requests: int
    errors: int
    threads: int
    connections: int
    pid: int
    raw: Dict[str, Any] = field(repr=False, compare=False)

    @classmethod
    def from_json(cls, v: Dict[str, Any]) -> "Status":
        return cls(
            float(v.get("uptime_s", 0.0)),
            int(v.get("requests", 0)),
            int(v.get("errors", 0)),
            int(v.get("threads", 0)),
            int(v.get("connections", 0)),
            int(v.get("pid", 0)),
            v,
        )


@dataclass(frozen=True)
class ReloadResult:
    """What a reload loaded: the new generation, skill and domain names, and what it skipped."""

    generation: int
    skills: List[str]
    domains: List[str]
    skipped: List[str]


def pose_list(value: "Pose | ToolPose | Sequence[Optional[float]]", n: int, what: str) -> List[Optional[float]]:
    """A pose for a request: a Pose/ToolPose or a sequence of n numbers (None leaves a target entry unscored)."""
    if isinstance(value, (Pose, ToolPose)):
        out: List[Optional[float]] = list(value.to_list())
    else:
        out = [None if v is None else float(v) for v in value]
    if len(out) != n:
        raise ValueError(f"{what}: expected {n} numbers, got {len(out)}")
    return out
