"""``lera-flow serve --workers N``: N server processes on one socket, sharing one limit and one budget.

The parent holds the port, makes the shared parts (``SharedGate``'s count of
replans in flight, and the ``RunLimits`` of the run engine: one semaphore for
model calls in flight and one budget ledger) and forks N processes that each
serve the same app on their own ``SO_REUSEPORT`` socket; the kernel spreads
the connections over them. SIGTERM or Ctrl-C to the parent is passed on: every process drains as a
single server does. Not for ``--workers 1``: that is ``shutdown.serve_app``.
"""

from __future__ import annotations

import multiprocessing as mp
import os
import signal
import socket
import sys
import threading
import time
from types import FrameType
from typing import Any, Callable

from lera_flow.errors import ServiceBusy, ServiceUnavailable, UsageError
from lera_flow.http_common.admission import DRAIN_RETRY_AFTER_S, Gate
from lera_flow.service.settings import ServiceSettings


class SharedGate(Gate):
    """A ``Gate`` whose count of replans in flight is shared by every server process.

    Admission checks the shared count; the drain waits for this process's own calls."""

    def __init__(self, limit: int, ctx: Any) -> None:
        super().__init__(limit)
        self._shared_lock = ctx.Lock()
        self._shared = ctx.Value("q", 0, lock=False)

    @property
    def in_flight(self) -> int:
        return int(self._shared.value)

    def admit(self) -> None:
        with self._lock:
            if self._draining:
                raise ServiceUnavailable("the service is shutting down", retry_after_s=DRAIN_RETRY_AFTER_S)
            with self._shared_lock:
                if self._shared.value >= self.limit:
                    raise ServiceBusy(
                        f"all {self.limit} slots for calls in flight are taken; retry later",
                        retry_after_s=self._typical_latency_s(),
                    )
                self._shared.value += 1
            self._in_flight += 1

    def release(self, latency_s: float | None = None) -> None:
        with self._shared_lock:
            self._shared.value -= 1
        super().release(latency_s)


def reuse_port_socket(host: str, port: int) -> socket.socket:
    """A socket bound to (host, port) with ``SO_REUSEPORT``: each server process listens on its
    own, and the kernel spreads the connections over them."""
    try:
        family, kind, proto, _, address = socket.getaddrinfo(host, port, type=socket.SOCK_STREAM)[0]
        sock = socket.socket(family, kind, proto)
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEPORT, 1)
        sock.bind(address)
    except OSError as exc:
        raise UsageError(f"cannot listen on {host}:{port}: {exc.strerror or exc}") from None
    return sock


def serve_workers(settings: ServiceSettings, *, workers: int, token_required: bool,
                  details: Callable[[str], str]) -> int:
    """Serve ``settings`` from ``workers`` forked processes until a signal drains them all."""
    import uvicorn

    from lera_flow.http_common.shutdown import DrainingServer
    from lera_flow.router.run_limits import RunLimits

    ctx = mp.get_context("fork")
    router_settings = settings.router
    limits = RunLimits.for_processes(ctx, router_settings.max_concurrency, router_settings.budget_usd,
                                     router_settings.max_calls)
    gate = SharedGate(settings.max_in_flight, ctx)
    reserved = reuse_port_socket(settings.host, settings.port)  # bound, never listening: it holds the port
    host, port = reserved.getsockname()[:2]
    url = f"http://{f'[{host}]' if ':' in host else host}:{port}"

    parent = os.getpid()

    def child() -> None:
        os.setpgrp()  # a terminal's Ctrl-C reaches the parent only, which passes on one SIGTERM
        threading.Thread(target=_drain_when_orphaned, args=(parent,), daemon=True).start()
        from lera_flow.router.build import build_router
        from lera_flow.service.app import create_app

        router = build_router(router_settings, limiter=limits.limiter(), accounting=limits.accounting())
        app = create_app(settings, router=router, gate=gate)
        config = uvicorn.Config(app, log_level="warning", access_log=False, lifespan="on",
                                timeout_graceful_shutdown=max(1, int(settings.shutdown_timeout_s)))
        server = DrainingServer(config, gate=gate, shutdown_timeout_s=settings.shutdown_timeout_s)
        sock = reuse_port_socket(host, port)
        sock.listen(2048)
        server.run(sockets=[sock])

    access = "bearer token required" if token_required else "no token (loopback only)"
    print(f"lera-flow serve: listening on {url} ({access}; {workers} processes); {details(url)}", flush=True)
    processes = [ctx.Process(target=child, name=f"lera-flow-serve-{i}", daemon=False) for i in range(workers)]
    for process in processes:
        process.start()

    def pass_on(signum: int, frame: FrameType | None) -> None:
        for process in processes:
            if process.is_alive() and process.pid is not None:
                os.kill(process.pid, signal.SIGTERM)

    previous = {s: signal.signal(s, pass_on) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        for process in processes:
            process.join()
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
        reserved.close()
    print("lera-flow serve: stopped", file=sys.stderr, flush=True)
    return 0 if all(p.exitcode == 0 for p in processes) else 1


def _drain_when_orphaned(parent: int) -> None:
    """A server process must not outlive the parent that started it: drain and stop."""
    while os.getppid() == parent:
        time.sleep(1.0)
    os.kill(os.getpid(), signal.SIGTERM)
