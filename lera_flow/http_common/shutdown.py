"""Graceful shutdown of a lera-flow server: on SIGTERM, finish what is in flight, refuse the rest.

The first SIGTERM (or Ctrl-C) sets the ``Gate`` draining: ``DrainMiddleware``
answers every new request 503 with ``Retry-After`` and ``Connection: close``,
calls in flight run to the end, and once nothing is in flight and no request
came for a moment, ``DrainingServer`` stops uvicorn (exit code 0). Calls still
in flight after ``--shutdown-timeout`` are abandoned: the process exits without
waiting for their threads. A second signal stops at once. ``serve_app`` binds the
socket, says where it listens and runs the server until then.
"""

from __future__ import annotations

import os
import signal
import socket
import sys
import threading
from types import FrameType
from typing import Any, Callable

import uvicorn

from lera_flow.errors import ServiceUnavailable, UsageError
from lera_flow.http_common.admission import DRAIN_RETRY_AFTER_S, Gate, Receive, Scope, Send, request_id_of
from lera_flow.http_common.error_status import send_error

QUIET_S = 0.5
"""How long no request may arrive before a draining server closes its socket."""
ABANDON_S = 0.3
"""How long the routes of abandoned calls get to answer 503 before the server stops."""


class DrainMiddleware:
    """ASGI middleware: 503 for every request once the gate drains; ``Connection: close`` on
    answers given while draining, so no idle keep-alive connection outlives the server."""

    def __init__(self, app: Any, gate: Gate) -> None:
        self.app = app
        self.gate = gate

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        self.gate.touch()
        if self.gate.draining:
            refusal = ServiceUnavailable("the service is shutting down", retry_after_s=DRAIN_RETRY_AFTER_S)
            await send_error(send, refusal, request_id=request_id_of(scope), extra_headers=[("connection", "close")])
            return

        async def closing_send(message: dict[str, Any]) -> None:
            if message["type"] == "http.response.start" and self.gate.draining:
                message = {**message, "headers": list(message.get("headers") or ()) + [(b"connection", b"close")]}
            await send(message)

        await self.app(scope, receive, closing_send)


def bind(host: str, port: int) -> socket.socket:
    """A listening-ready socket on (host, port); port 0 picks a free one."""
    try:
        family, kind, proto, _, address = socket.getaddrinfo(host, port, type=socket.SOCK_STREAM)[0]
        sock = socket.socket(family, kind, proto)
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        sock.bind(address)
    except OSError as exc:
        raise UsageError(f"cannot listen on {host}:{port}: {exc.strerror or exc}") from None
    return sock


def serve_app(
    app: Any,
    *,
    command: str,
    host: str,
    port: int,
    gate: Gate,
    shutdown_timeout_s: float,
    token_required: bool,
    details: Callable[[str], str],
) -> int:
    """Run ``app`` on (host, port) until a signal drains and stops it; 0 after a clean stop.

    Prints ``lera-flow COMMAND: listening on URL (access); details(URL)`` first (a caller
    that asked for port 0 reads the port there), and ``stopped`` on stderr at the end."""
    sock = bind(host, port)
    bound_host, bound_port = sock.getsockname()[:2]
    url = f"http://{f'[{bound_host}]' if ':' in bound_host else bound_host}:{bound_port}"
    config = uvicorn.Config(
        app, log_level="warning", access_log=False, lifespan="on",
        timeout_graceful_shutdown=1,  # the drain has already waited its --shutdown-timeout
    )
    server = DrainingServer(config, gate=gate, shutdown_timeout_s=shutdown_timeout_s)
    access = "bearer token required" if token_required else "no token (loopback only)"
    print(f"lera-flow {command}: listening on {url} ({access}); {details(url)}", flush=True)
    try:
        server.run(sockets=[sock])
    finally:
        sock.close()
    print(f"lera-flow {command}: stopped", file=sys.stderr, flush=True)
    if gate.in_flight:  # abandoned calls: their threads would hold the exit until each call ends
        sys.stdout.flush()
        os._exit(0)
    return 0


class DrainingServer(uvicorn.Server):
    """uvicorn's server, with a drain before the stop."""

    def __init__(self, config: Any, *, gate: Gate, shutdown_timeout_s: float) -> None:
        super().__init__(config)
        self.gate = gate
        self.shutdown_timeout_s = shutdown_timeout_s

    def handle_exit(self, sig: int, frame: FrameType | None) -> None:
        if self.gate.draining:  # a second signal: stop now
            self._give_up(f"a second {signal.Signals(sig).name}: stopping now")
            return
        name = signal.Signals(sig).name
        print(f"lera-flow: {name}: finishing the calls in flight, refusing new ones (503)", file=sys.stderr,
              flush=True)
        self.gate.start_draining()
        threading.Thread(target=self._exit_when_quiet, name="lera-flow-drain", daemon=True).start()

    def _exit_when_quiet(self) -> None:
        if self.gate.wait_quiet(quiet_s=QUIET_S, timeout_s=self.shutdown_timeout_s):
            self.should_exit = True
        elif not self.gate.abandoned:
            self._give_up(f"calls still in flight after {self.shutdown_timeout_s:g} s; stopping anyway")

    def _give_up(self, why: str) -> None:
        """Answer the calls in flight 503 (their routes watch the gate), then stop."""
        print(f"lera-flow: {why}", file=sys.stderr, flush=True)
        self.gate.abandon()
        stop = threading.Timer(ABANDON_S, lambda: setattr(self, "should_exit", True))
        stop.daemon = True
        stop.start()
