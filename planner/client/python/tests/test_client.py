"""The client against the real daemon: every method, the dataclasses, errors, progress."""

from __future__ import annotations

import math
import os
import socket
import subprocess
import sys
from pathlib import Path

import pytest

from lsp_client import (
    Client,
    Configuration,
    DaemonNotRunning,
    InvalidParams,
    MethodNotFound,
    PlanResult,
    Pose,
    Progress,
    RpcError,
)

NPM_TARGET = Pose(0.5, 0.2, 0.06, math.pi / 2, 0.0, 0.0)  # standing on a side: through the wall


def test_not_running_names_the_socket(short_tmp: Path) -> None:
    path = str(short_tmp / "nobody.sock")
    with pytest.raises(ConnectionError) as e:
        Client(path)
    assert isinstance(e.value, DaemonNotRunning)
    assert path in str(e.value) and "no such file" in str(e.value)
    # A socket file nobody listens on (a dead daemon's): refused, also named.
    stale = str(short_tmp / "stale.sock")
    s = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    s.bind(stale)
    s.close()
    with pytest.raises(DaemonNotRunning, match="refused") as e:
        Client(stale)
    assert e.value.socket_path == stale


def test_socket_from_environment(daemon, monkeypatch) -> None:
    monkeypatch.setenv("LSP_PLANNERD_SOCKET", daemon.socket_path)
    with Client() as c:
        assert c.status().pid == daemon.process.pid
    monkeypatch.delenv("LSP_PLANNERD_SOCKET")
    with pytest.raises(ValueError, match="LSP_PLANNERD_SOCKET"):
        Client()


def test_status(client: Client) -> None:
    before = client.status()
    client.skills()
    after = client.status()
    assert after.requests >= before.requests + 2  # the skills call and the first status
    assert after.threads >= 1 and after.uptime_s >= before.uptime_s


def test_skills(client: Client) -> None:
    skills = client.skills()
    assert sorted(s.name for s in skills) == ["pick", "pivot", "place", "pull", "push"]
    pull = client.skills("pull")
    assert len(pull) == 1 and "value" in pull[0].tensors and pull[0].file.endswith("pull.h5")
    with pytest.raises(InvalidParams) as e:
        client.skills("fly")
    assert e.value.field == "name" and e.value.code == -32602 and "fly" in e.value.message


def test_domains(client: Client) -> None:
    domains = {d.name: d for d in client.domains()}
    assert sorted(domains) == ["npm", "pm", "ppm"]
    npm = domains["npm"]
    assert "pull_center" in npm.actions and "AtWall" in npm.predicates
    assert npm.init == ["(OnTable o)"]
    assert npm.geometry is not None and npm.geometry["domain"] == "npm"


def test_plan_returns_named_poses(client: Client) -> None:
    r = client.plan("npm", NPM_TARGET, solutions=2, seed=1)
    assert isinstance(r, PlanResult) and r.stats.status
    assert r.solutions, r.raw
    best = r.solutions[0]
    assert best.skeleton[-1] == "pull_center" and "pivot" in best.skeleton
    assert best.actions == [op.split("(")[0] for op in best.skeleton]
    assert len(best.steps) == len(best.subgoals) == len(best.skeleton)
    final = best.subgoals[-1].object
    assert isinstance(final, Pose)
    # The final error is the distance to the scored target; the pose fields are that pose's.
    err = math.sqrt(sum((a - b) ** 2 for a, b in zip(final.to_list()[:5], NPM_TARGET.to_list()[:5])))
    assert err <= best.final_error + 1e-9
    assert best.final_error < 0.05  # the domain's success_error
    assert r.stats.first_solution_ms is not None and r.stats.iterations >= 1


def test_plan_with_configuration_and_unscored_entries(client: Client) -> None:
    # Only x, y and the roll are scored (None: free); the start given as a whole configuration.
    start = Configuration(Pose(0.5, 0.0, 0.04, 0, 0, 0.3), Pose(0.4, 0.0, 0.04, 0, 0, 0))
    r = client.plan("npm", {"object": [0.5, 0.2, None, math.pi / 2, None, None]}, initial=start, solutions=1, seed=1)
    assert r.solutions and r.solutions[0].final_error < 0.05


def test_plan_errors_name_the_field(client: Client) -> None:
    with pytest.raises(InvalidParams) as e:
        client.plan("nowhere", NPM_TARGET)
    assert e.value.field == "domain" and "nowhere" in e.value.message
    with pytest.raises(InvalidParams) as e:
        client.plan("npm", Pose(5.0, 0.2, 0.06, 0, 0, 0))
    assert e.value.field == "target.object[0]" and "outside the workspace" in e.value.message
    with pytest.raises(InvalidParams) as e:
        client.plan("npm", NPM_TARGET, solutions=0)
    assert e.value.field == "solutions"
    with pytest.raises(ValueError, match="target.object"):
        client.plan("npm", {"object": [0.5, 0.2]})  # caught before sending
    with pytest.raises(MethodNotFound) as e:
        client.call("fly")
    assert isinstance(e.value, RpcError) and e.value.code == -32601
    # The connection is still usable after errors.
    assert client.status().pid > 0


def test_verify(client: Client) -> None:
    r = client.plan("npm", NPM_TARGET, solutions=1, seed=1)
    v = client.verify("npm", NPM_TARGET, r.solutions[0])
    assert [s.action for s in v.steps] == r.solutions[0].actions
    assert v.planned_final_error == pytest.approx(r.solutions[0].final_error, abs=1e-9)
    assert v.final_error >= 0 and all(s.residual >= 0 for s in v.steps)
    with pytest.raises(InvalidParams) as e:
        client.verify("npm", NPM_TARGET, r.solutions[0], steps=0)
    assert e.value.field == "steps"


def test_execute_in_physics(client: Client) -> None:
    # The tiny store's policies need not reach the target in MuJoCo: this checks the round trip (the
    # plan executed, step by step, against the plan the daemon made) and the errors, not success.
    r = client.execute("npm", NPM_TARGET, solutions=1, seed=1, horizon_s=2.0, replan=0, friction_scale=0.7,
                       disturbance_force=(0.0, 2.0, 0.0), disturbance_start_s=0.5, disturbance_duration_s=0.2, perturbation_seed=3)
    assert r.plan is not None and r.steps
    assert [s.action for s in r.steps] == r.plan.actions[:len(r.steps)]
    assert r.final_error >= 0 and r.sim_s > 0 and r.wall_ms > 0 and r.replans == []
    assert r.raw["disturbance"]["force"] == [0.0, 2.0, 0.0]
    samples = r.raw["samples"]
    assert samples and all(a["t"] <= b["t"] for a, b in zip(samples, samples[1:]))
    with pytest.raises(InvalidParams) as e:
        client.execute("npm", NPM_TARGET, solutions=1, seed=1, friction_scale=-1.0)
    assert e.value.field == "friction_scale"
    with pytest.raises(ValueError, match="disturbance_force"):
        client.execute("npm", NPM_TARGET, disturbance_force=(1.0, 2.0))


def test_reload(client: Client) -> None:
    before = client.status().raw["reloads"]["ok"]
    r = client.reload()
    assert r.generation >= 2 and "push" in r.skills and "npm" in r.domains
    assert client.status().raw["reloads"]["ok"] == before + 1


def test_pip_install_offline(short_tmp: Path) -> None:
    pytest.importorskip("pip")
    source = Path(__file__).resolve().parents[1]
    target = short_tmp / "site"
    rc = subprocess.run([sys.executable, "-m", "pip", "install", "--no-index", "--no-deps", "--quiet", "--target", str(target),
                         str(source)], capture_output=True, text=True)
    assert rc.returncode == 0, rc.stdout + rc.stderr
    probe = subprocess.run([sys.executable, "-c", "import lsp_client; print(lsp_client.__file__)"], capture_output=True,
                           text=True, cwd=str(short_tmp), env={**os.environ, "PYTHONPATH": str(target)})
    assert probe.returncode == 0, probe.stderr
    assert Path(probe.stdout.strip()).resolve() == (target / "lsp_client" / "__init__.py").resolve()


def test_symbolic_start_from_poses(client: Client) -> None:
    target = {"object": [0.45, 0.1, 0.2, 0.0, 0.0, 0.0]}
    # Default start: the problem's init; the block is out of reach, so the hook plan.
    r = client.plan("pm", target, solutions=1, seed=1)
    assert r.symbolic_start is not None and r.symbolic_start.source == "problem"
    assert "(Reachable o)" not in r.symbolic_start.atoms
    assert r.solutions and len(r.solutions[0].steps) == 5
    # The block moved within reach: the derived start has Reachable and the plan is one pick.
    near = {"object": [0.5, 0.1, 0.025, 0.0, 0.0, 0.0]}
    r = client.plan("pm", target, initial=near, solutions=1, seed=1)
    assert r.symbolic_start.source == "geometry"
    facts = {f.atom: f for f in r.symbolic_start.facts}
    assert facts["(Reachable o)"].holds and "0.510 m" in facts["(Reachable o)"].reason
    assert "(Reachable o)" in r.symbolic_start.atoms
    assert r.solutions and r.solutions[0].skeleton == ["pick_object"]
    # Beyond the reach: not Reachable, with the distance.
    far = {"object": [0.85, 0.3, 0.025, 0.0, 0.0, 0.0]}
    r = client.plan("pm", target, initial=far, solutions=1, seed=1)
    facts = {f.atom: f for f in r.symbolic_start.facts}
    assert not facts["(Reachable o)"].holds and "0.901 m" in facts["(Reachable o)"].reason
    # An explicit symbolic_init wins over the poses.
    r = client.plan("pm", target, initial=near, symbolic_init=["(Graspable o)", "(Reachable t)", "(HandEmpty r)", "(OnTable o)"],
                    solutions=1, seed=1)
    assert r.symbolic_start.source == "request" and "(Reachable o)" not in r.symbolic_start.atoms
    assert not r.solutions or len(r.solutions[0].steps) == 5


def test_why_no_plan_npm_beyond_the_pull_box(client: Client) -> None:
    # Standing on a side at y = -0.3: pull_center starts at the wall (y = 0.31) and the pull skill's
    # box reaches 0.5 m, so every family that turns the box stops short; the others are screened out.
    r = client.plan("npm", Pose(0.5, -0.3, 0.06, math.pi / 2, 0, 0), solutions=1, seed=1)
    assert not r.solutions and r.explanation is not None
    e = r.explanation
    missed = [f for f in e.families if f.outcome == "missed"]
    assert missed and all(f.skeleton[-1] == "pull_center" for f in missed)
    for f in missed:
        box = [b for b in f.bounds if b.kind == "skill_box" and "pull_center" in b.what and "pull state y" in b.what]
        # On the edge: within the explanation's 1 % of the box's extent (lo = -0.5).
        assert box and box[0].hi == pytest.approx(0.5) and box[0].value >= box[0].hi - 0.01 * (box[0].hi - box[0].lo), f.raw
    assert any(f.outcome == "screened" and f.bounds and f.bounds[0].kind == "fixed_coordinate" for f in e.families)
    assert "pull_center" in e.summary and "pull state y" in e.summary
    assert e.best_final_error is not None and e.best_final_error > 0.05
    assert e.nearest is not None and e.nearest.object.y > -0.3 + 0.05  # the nearest reached stays inside the box
    # The coordinate it misses, and by how much: y, by the distance from the nearest reached.
    gap = [b for b in e.target_bounds if b.kind == "nearest"]
    assert gap and gap[0].what == "target.object.y"
    assert gap[0].by == pytest.approx(e.nearest.object.y + 0.3, abs=1e-9)
    assert "misses target.object.y by" in e.summary


def test_why_no_plan_pm_beyond_reach(client: Client) -> None:
    r = client.plan("pm", {"object": [0.95, 0.1, 0.2, 0.0, 0.0, 0.0]}, solutions=1, seed=1)
    assert not r.solutions and r.explanation is not None
    (b,) = [b for b in r.explanation.target_bounds if b.kind == "reach"]
    assert b.hi == pytest.approx(0.7)
    assert b.by == pytest.approx(math.hypot(0.95, 0.1) - 0.7, abs=1e-9)
    assert "beyond the robot's 0.700 m reach" in r.explanation.summary


def test_explain_on_request(client: Client) -> None:
    r = client.plan("npm", NPM_TARGET, solutions=2, seed=1, explain=True)
    assert r.solutions and r.explanation is not None
    reached = [f for f in r.explanation.families if f.outcome == "reached"]
    assert sorted(tuple(f.skeleton) for f in reached) == sorted(tuple(s.skeleton) for s in r.solutions)
    assert r.explanation.summary.startswith(f"Found {len(r.solutions)} solution(s)")
    assert client.plan("npm", NPM_TARGET, solutions=1, seed=1).explanation is None  # only when asked
