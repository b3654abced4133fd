"""lsp-plannerd under systemd's protocols: the unit files pass `systemd-analyze verify`, a socket
handed over by socket activation is served (and left in place at exit), and the daemon reports
READY=1 when serving and RELOADING=1 then READY=1 around a reload. Skips what this machine lacks."""

from __future__ import annotations

import os
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Callable, Iterator, List

import pytest

SOURCE = Path(os.environ.get("LSP_SOURCE_DIR", Path(__file__).resolve().parents[2]))
sys.path.insert(0, str(SOURCE / "planner" / "client" / "python"))

from lsp_client import Client, DaemonNotRunning  # noqa: E402

WAIT_S = 60.0  # a bound on waiting for the daemon to load, not a measured time


def env_path(name: str) -> Path:
    value = os.environ.get(name)
    if not value:
        pytest.skip(f"${name} is not set (run through ctest)")
    return Path(value)


@pytest.fixture()
def tmp() -> Iterator[Path]:
    with tempfile.TemporaryDirectory(prefix="lsp-sd-", dir="/tmp") as d:
        yield Path(d)


def test_units_pass_systemd_analyze_verify(tmp: Path) -> None:
    analyze = shutil.which("systemd-analyze")
    if analyze is None:
        pytest.skip("systemd-analyze is not installed")
    build = env_path("LSP_BUILD_DIR")
    rc = subprocess.run(["bash", str(SOURCE / "scripts/systemd/install.sh"), "--render-only", str(tmp)], capture_output=True, text=True,
                        env={**os.environ, "LSP_BUILD_DIR": str(build)})
    assert rc.returncode == 0, rc.stderr
    units = [tmp / "lsp-plannerd.socket", tmp / "lsp-plannerd.service"]
    service = units[1].read_text()
    assert "Type=notify" in service and "@" not in service.replace("$MAINPID", "")
    out = subprocess.run([analyze, "verify"] + [str(u) for u in units], capture_output=True, text=True, cwd=str(tmp))
    assert out.returncode == 0, out.stdout + out.stderr
    # A broken unit fails the same check: the test can fail.
    (tmp / "lsp-plannerd.service").write_text(service.replace("Type=notify", "Type=notifyy"))
    bad = subprocess.run([analyze, "verify"] + [str(u) for u in units], capture_output=True, text=True, cwd=str(tmp))
    assert bad.returncode != 0 or "notifyy" in bad.stderr


class NotifyListener:
    """The service manager's end of NOTIFY_SOCKET: a datagram socket collecting the daemon's messages."""

    def __init__(self, path: Path) -> None:
        self.path = str(path)
        self.sock = socket.socket(socket.AF_UNIX, socket.SOCK_DGRAM)
        self.sock.bind(self.path)
        self.messages: List[str] = []

    def wait_until(self, start: int, done: Callable[[List[str]], bool]) -> List[str]:
        """The messages from index `start` on, once `done` holds for them."""
        deadline = time.monotonic() + WAIT_S
        while not done(self.messages[start:]):
            left = deadline - time.monotonic()
            assert left > 0, f"not within {WAIT_S} s; got {self.messages[start:]}"
            self.sock.settimeout(left)
            self.messages.append(self.sock.recv(4096).decode())
        return self.messages[start:]


def has_line(line: str) -> Callable[[List[str]], bool]:
    return lambda messages: any(line in m.splitlines() for m in messages)


def test_socket_activation_and_notifications(tmp: Path) -> None:
    activate = shutil.which("systemd-socket-activate")
    if activate is None:
        pytest.skip("systemd-socket-activate is not installed")
    plannerd = env_path("LSP_PLANNERD")
    domains = env_path("LSP_DOMAINS_DIR")
    store = tmp / "store"
    store.mkdir()
    sock = tmp / "activated.sock"
    notify = NotifyListener(tmp / "notify")
    log = open(tmp / "daemon.log", "w")
    # systemd-socket-activate binds the socket and passes it as fd 3 (LISTEN_FDS=1, LISTEN_PID) on the
    # first connection; lsp-plannerd gets no --socket at all.
    proc = subprocess.Popen([activate, "-l", str(sock), "-E", f"NOTIFY_SOCKET={notify.path}", str(plannerd), "--store", str(store),
                             "--domains", str(domains)], stdout=log, stderr=subprocess.STDOUT)
    try:
        deadline = time.monotonic() + WAIT_S
        while not sock.exists():
            assert proc.poll() is None and time.monotonic() < deadline, (tmp / "daemon.log").read_text()
            time.sleep(0.02)
        with Client(str(sock)) as c:  # this connection starts the daemon; it is answered once loaded
            status = c.status()
            first = notify.wait_until(0, has_line("READY=1"))
            assert status.pid == proc.pid  # systemd-socket-activate execs the daemon in its own process
            assert not has_line("RELOADING=1")(first)
            # A reload (the method, then SIGHUP): RELOADING=1 with its MONOTONIC_USEC, then READY=1.
            for generation, trigger in ((2, c.reload), (3, lambda: proc.send_signal(signal.SIGHUP))):
                n = len(notify.messages)
                trigger()
                got = notify.wait_until(n, lambda ms: any(f"serving generation {generation}" in m for m in ms))
                lines = got[0].splitlines()
                assert "RELOADING=1" in lines and any(x.startswith("MONOTONIC_USEC=") for x in lines), got
                assert "READY=1" in got[-1].splitlines(), got
        proc.send_signal(signal.SIGTERM)
        assert proc.wait(timeout=WAIT_S) == 0, (tmp / "daemon.log").read_text()
        notify.wait_until(0, has_line("STOPPING=1"))
        # The socket belongs to the activator: the daemon leaves it, and no daemon answers on it now.
        assert sock.exists()
        with pytest.raises(DaemonNotRunning):
            Client(str(sock))
        assert "socket activation: serving the inherited socket" in (tmp / "daemon.log").read_text()
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
        log.close()


def test_socket_is_still_required_without_activation(tmp: Path) -> None:
    plannerd = env_path("LSP_PLANNERD")
    store = tmp / "store"
    store.mkdir()
    env = {k: v for k, v in os.environ.items() if not k.startswith("LISTEN_")}
    r = subprocess.run([str(plannerd), "--store", str(store), "--domains", str(env_path("LSP_DOMAINS_DIR"))], capture_output=True,
                       text=True, env=env, timeout=WAIT_S)
    assert r.returncode == 2 and "--socket is required" in r.stderr
