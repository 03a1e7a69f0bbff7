"""lera-flow's HTTP servers for tests: as a child process (real signals) or a uvicorn thread.

``ServerProcess`` runs ``python -m lera_flow serve|serve-env ... --port 0``,
reads the URL from its first line, and on ``stop()`` sends SIGTERM (or
SIGKILL) and checks that the process is gone. ``ThreadedServer`` runs an ASGI
app in a real uvicorn on 127.0.0.1 inside the test process, for fast tests.
"""

from __future__ import annotations

import os
import re
import signal
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path
from typing import Any, Mapping

import httpx

ROOT = Path(__file__).resolve().parent.parent
_URL = re.compile(r"listening on (http://\S+?)[ ;(]")


class ServerProcess:
    """``lera-flow COMMAND ARGS`` listening on a loopback port (by default a free one)."""

    def __init__(self, command: str, *args: str, env: Mapping[str, str] | None = None,
                 cwd: str | Path | None = None, port: int = 0) -> None:
        self.argv = [sys.executable, "-m", "lera_flow", command, *args, "--port", str(port)]
        self.env = {**os.environ, **(env or {})}
        self.cwd = str(cwd or ROOT)
        self.proc: subprocess.Popen[str] | None = None
        self.url = ""
        self.banner = ""
        """The first line it printed (where it listens, and what it writes where)."""
        self.stderr = ""

    def start(self, timeout_s: float = 60.0, health: str = "/v1/health") -> "ServerProcess":
        self.env.setdefault("PYTHONPATH", str(ROOT))
        self._stderr = tempfile.TemporaryFile(mode="w+")  # a pipe could fill up and stall the server
        self.proc = subprocess.Popen(self.argv, cwd=self.cwd, env=self.env, stdout=subprocess.PIPE,
                                     stderr=self._stderr, text=True)
        assert self.proc.stdout is not None
        line = self.proc.stdout.readline()  # the server prints where it listens, then nothing
        match = _URL.search(line)
        if match is None:
            self.kill()
            raise AssertionError(f"{self.argv[3]} did not start: {line!r} {self.stderr[-3000:]}")
        self.url = match.group(1)
        self.banner = line
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            try:
                if httpx.get(self.url + health, timeout=2).status_code < 500:
                    return self
            except httpx.TransportError:
                time.sleep(0.05)
        self.kill()
        raise AssertionError(f"{self.url}{health} never answered")

    @property
    def pid(self) -> int:
        assert self.proc is not None
        return self.proc.pid

    def stop(self, sig: int = signal.SIGTERM, timeout_s: float = 60.0) -> int:
        """Signal the server, wait for it to exit and return its exit code (it is gone after)."""
        assert self.proc is not None
        if self.proc.poll() is None:
            self.proc.send_signal(sig)
        try:
            code = self.proc.wait(timeout=timeout_s)
        finally:
            self.kill()
        return code

    def wait(self, timeout_s: float = 60.0) -> int:
        """Wait for the server to exit by itself; its exit code (it is gone after)."""
        assert self.proc is not None
        try:
            return self.proc.wait(timeout=timeout_s)
        finally:
            self.kill()

    def kill(self) -> None:
        if self.proc is None:
            return
        if self.proc.poll() is None:
            self.proc.kill()
            self.proc.wait(timeout=30)
        if not self._stderr.closed:
            self._stderr.seek(0)
            self.stderr = self._stderr.read()
            self._stderr.close()
        if self.proc.stdout is not None:
            self.proc.stdout.close()
        assert self.proc.poll() is not None

    def __enter__(self) -> "ServerProcess":
        return self.start()

    def __exit__(self, *exc: object) -> None:
        self.kill()


class ThreadedServer:
    """An ASGI app in a real uvicorn on 127.0.0.1 (a free port), in a thread of this process."""

    def __init__(self, app: Any) -> None:
        import uvicorn

        from lera_flow.http_common.shutdown import bind

        self.app = app
        self._sock = bind("127.0.0.1", 0)
        self.url = f"http://127.0.0.1:{self._sock.getsockname()[1]}"
        self.server = uvicorn.Server(uvicorn.Config(app, log_level="warning", access_log=False, lifespan="on"))
        self._thread = threading.Thread(target=self.server.run, kwargs={"sockets": [self._sock]}, daemon=True)

    def start(self) -> "ThreadedServer":
        self._thread.start()
        deadline = time.monotonic() + 30
        while not self.server.started and time.monotonic() < deadline:
            time.sleep(0.01)
        assert self.server.started, "uvicorn did not start"
        return self

    def stop(self) -> None:
        self.server.should_exit = True
        self._thread.join(timeout=30)
        self._sock.close()
        assert not self._thread.is_alive()

    def __enter__(self) -> "ThreadedServer":
        return self.start()

    def __exit__(self, *exc: object) -> None:
        self.stop()
