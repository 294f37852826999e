"""Fixtures of the Python client tests: real slithers-server processes on loopback (port 0).

Run by ctest (tests/python/CMakeLists.txt) with the built programs in the environment:
  SLITHERS_SERVER_BIN  slithers-server     SLITHERS_CLI_BIN  the `slithers` CLI
  SLITHERS_OPENSSL     openssl             SLITHERS_SOURCE_DIR  the repository
A missing program fails the tests; nothing here skips (a skipped test is turned into a failure).
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path
from typing import Dict, Iterator, List, Optional

import pytest

SOURCE_DIR = Path(os.environ.get("SLITHERS_SOURCE_DIR", Path(__file__).resolve().parents[2]))
sys.path.insert(0, str(SOURCE_DIR / "client" / "python"))

import slithers  # noqa: E402

START_TIMEOUT_S = 60.0  # a loaded CI machine; the server starts in well under a second
STOP_TIMEOUT_S = 30.0


def required_program(env: str) -> str:
    path = os.environ.get(env, "")
    if not path or not os.access(path, os.X_OK):
        pytest.fail(f"{env} is not set to an executable ({path!r}); run the tests through ctest "
                    "(tests/python/CMakeLists.txt)", pytrace=False)
    return path


class Server:
    """A slithers-server process listening on 127.0.0.1:<free port>."""

    def __init__(self, args: List[str], env: Optional[Dict[str, str]] = None, log: Optional[Path] = None) -> None:
        binary = required_program("SLITHERS_SERVER_BIN")
        self.log = log
        full_env = dict(os.environ)
        full_env.update(env or {})
        self.proc = subprocess.Popen([binary, "--listen", "127.0.0.1:0", *args], stdout=subprocess.PIPE,
                                     stderr=open(log, "wb") if log else subprocess.DEVNULL, env=full_env,
                                     text=True)
        self.port = self._read_port()
        self.target = f"127.0.0.1:{self.port}"
        # Keep draining stdout so the server never blocks on a full pipe.
        threading.Thread(target=self.proc.stdout.read, daemon=True).start()  # type: ignore[union-attr]

    def _read_port(self) -> int:
        found: List[int] = []

        def read() -> None:
            for line in self.proc.stdout:  # type: ignore[union-attr]
                if line.startswith("listening on port "):
                    found.append(int(line.split()[-1]))
                    return

        reader = threading.Thread(target=read, daemon=True)
        reader.start()
        reader.join(START_TIMEOUT_S)
        if not found:
            self.stop()
            log = self.log.read_text(errors="replace") if self.log and self.log.exists() else ""
            pytest.fail(f"slithers-server did not report its port within {START_TIMEOUT_S} s "
                        f"(exit {self.proc.returncode}); log:\n{log}", pytrace=False)
        return found[0]

    def stop(self) -> int:
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGTERM)
            try:
                self.proc.wait(STOP_TIMEOUT_S)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
        return self.proc.returncode


@pytest.fixture
def start_server(tmp_path: Path) -> Iterator:
    """Factory: start_server(*args, env=None) -> Server (stopped at the end of the test)."""
    servers: List[Server] = []

    def start(*args: str, env: Optional[Dict[str, str]] = None) -> Server:
        s = Server(list(args), env, log=tmp_path / f"server{len(servers)}.log")
        servers.append(s)
        return s

    yield start
    for s in servers:
        s.stop()


@pytest.fixture(scope="module")
def server(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Server]:
    """A plaintext server with a model directory, shared by a test module."""
    d = tmp_path_factory.mktemp("server")
    s = Server(["--model-dir", str(d / "models")], log=d / "server.log")
    yield s
    s.stop()


@pytest.fixture
def client(server: Server) -> Iterator[slithers.Client]:
    with slithers.Client(server.target, timeout=60.0, plan_timeout=300.0) as c:
        yield c


def run_cli(*args: str, env: Optional[Dict[str, str]] = None, timeout: float = 300.0) -> subprocess.CompletedProcess:
    """Runs the `slithers` CLI; returns the completed process (text output)."""
    full_env = {k: v for k, v in os.environ.items() if not k.startswith("SLITHERS_TLS") and k != "SLITHERS_TOKEN"}
    full_env.update(env or {})
    return subprocess.run([required_program("SLITHERS_CLI_BIN"), *args], capture_output=True, text=True,
                          env=full_env, timeout=timeout)


def wait_until(predicate, what: str, limit_s: float = 30.0, every_s: float = 0.05):
    """Polls predicate() until it returns a true value (bounded); fails the test otherwise."""
    end = time.monotonic() + limit_s
    while True:
        value = predicate()
        if value:
            return value
        if time.monotonic() > end:
            pytest.fail(f"{what}: not within {limit_s} s", pytrace=False)
        time.sleep(every_s)


def pytest_runtest_logreport(report: pytest.TestReport) -> None:
    """No test may skip silently: a skip becomes a failure."""
    if report.skipped and not hasattr(report, "wasxfail"):
        report.outcome = "failed"
        report.longrepr = f"skipped tests fail here (tests/python/conftest.py): {report.longrepr}"
