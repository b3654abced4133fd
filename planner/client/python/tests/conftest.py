"""Fixtures: a tiny trained store (lsp-train, once per session) and a real lsp-plannerd on a socket in
a temporary directory. Paths come from the environment (ctest sets them; see tests/CMakeLists.txt
of the project): LSP_PLANNERD, LSP_TRAIN, LSP_DOMAINS_DIR; LSP_TEST_STORE reuses a trained store."""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Iterator

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # importable from the source tree

from lsp_client import Client, DaemonNotRunning  # noqa: E402


def _env_path(name: str) -> Path:
    value = os.environ.get(name)
    if not value:
        pytest.skip(f"${name} is not set (run through ctest, which sets it)")
    return Path(value)


@pytest.fixture(scope="session")
def domains_dir() -> Path:
    return _env_path("LSP_DOMAINS_DIR")


@pytest.fixture(scope="session")
def short_tmp() -> Iterator[Path]:
    """A short temporary directory (socket paths are limited to 107 bytes)."""
    with tempfile.TemporaryDirectory(prefix="lsp-py-", dir="/tmp") as d:
        yield Path(d)


@pytest.fixture(scope="session")
def store(short_tmp: Path) -> Path:
    given = os.environ.get("LSP_TEST_STORE")
    if given:
        return Path(given)
    out = short_tmp / "store"
    train = _env_path("LSP_TRAIN")
    log = short_tmp / "train.log"
    with open(log, "w") as f:
        rc = subprocess.call([str(train), "train", "all", "--store", str(out), "--profile", "tiny", "--threads", "1"],
                             stdout=f, stderr=subprocess.STDOUT, timeout=900)
    assert rc == 0, log.read_text()
    return out


class Daemon:
    """lsp-plannerd as a child process; stopped with SIGTERM (then SIGKILL) at the end."""

    def __init__(self, socket_path: Path, store: Path, domains: Path, log: Path, extra: list) -> None:
        self.socket_path = str(socket_path)
        self.log = log
        self._log_file = open(log, "w")
        self.process = subprocess.Popen(
            [str(_env_path("LSP_PLANNERD")), "--store", str(store), "--domains", str(domains), "--socket", self.socket_path] + extra,
            stdout=self._log_file, stderr=subprocess.STDOUT)
        deadline = time.monotonic() + 60  # loading, not timing a result
        while True:
            try:
                Client(self.socket_path).close()
                return
            except DaemonNotRunning:
                if self.process.poll() is not None or time.monotonic() > deadline:
                    self.stop()
                    raise AssertionError("lsp-plannerd did not start:\n" + log.read_text())
                time.sleep(0.05)

    def stop(self) -> None:
        if self.process.poll() is None:
            self.process.terminate()
            try:
                self.process.wait(timeout=10)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait()
        self._log_file.close()


@pytest.fixture(scope="session")
def daemon(short_tmp: Path, store: Path, domains_dir: Path) -> Iterator[Daemon]:
    d = Daemon(short_tmp / "d.sock", store, domains_dir, short_tmp / "daemon.log", [])
    yield d
    d.stop()


@pytest.fixture()
def client(daemon: Daemon) -> Iterator[Client]:
    with Client(daemon.socket_path) as c:
        yield c
