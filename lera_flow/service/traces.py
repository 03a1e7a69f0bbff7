"""One JSONL trace line per request of the replanning service, with no secrets.

``TraceMiddleware`` gives each request an id (``X-Request-ID``, the caller's
own when it sends a sane one), times it, notes the status and the fields the
endpoint adds (``scope["state"]["trace"]``: pipeline, model, images by sha256,
plan sizes, cost) and hands the line to ``TraceLog``, which appends it whole
and passes every text through ``redact`` (with the service token).
"""

from __future__ import annotations

import json
import os
import re
import sys
import threading
import time
import uuid
from datetime import datetime, timezone
from pathlib import Path
from typing import Any, Iterable

from lera_flow.atomic_files import storage_error
from lera_flow.http_common.admission import Receive, Scope, Send
from lera_flow.redaction import redact

TRACE_VERSION = 1
MAX_FIELD_CHARS = 500
_REQUEST_ID = re.compile(r"^[A-Za-z0-9._-]{1,64}$")


class TraceLog:
    """Appends JSON lines to a file (``-``: standard output); safe across threads."""

    def __init__(self, path: str | None, *, secrets: Iterable[str | None] = ()) -> None:
        self.path = path
        self._secrets = tuple(s for s in secrets if s)
        self._lock = threading.Lock()
        self._fd: int | None = None
        self._warned = False
        if path and path != "-":
            target = Path(path)
            try:
                target.parent.mkdir(parents=True, exist_ok=True)
                self._fd = os.open(target, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o644)
            except OSError as exc:
                raise storage_error(exc, target, doing="open the trace file") from None

    def write(self, record: dict[str, Any]) -> None:
        """Append ``record`` as one line; long texts are cut to ``MAX_FIELD_CHARS`` first
        (a trace line is for finding a request, and redaction of a huge text costs time)."""
        short = {key: _cut(value) for key, value in record.items()}
        line = redact(json.dumps(short, sort_keys=True, default=str), self._secrets) + "\n"
        data = line.encode("utf-8")
        with self._lock:
            try:
                if self._fd is not None:
                    os.write(self._fd, data)  # one write per line, O_APPEND: lines never interleave
                elif self.path == "-":
                    sys.stdout.write(line)
                    sys.stdout.flush()
            except OSError as exc:
                if not self._warned:  # a full disk must not take the service down
                    self._warned = True
                    print(f"lera-flow serve: warning: traces are not written: {exc}", file=sys.stderr)

    def close(self) -> None:
        with self._lock:
            if self._fd is not None:
                os.close(self._fd)
                self._fd = None


def _cut(value: Any) -> Any:
    if isinstance(value, str) and len(value) > MAX_FIELD_CHARS:
        return f"{value[:MAX_FIELD_CHARS]}... ({len(value):,} chars)"
    return value


def new_request_id(given: bytes | None) -> str:
    if given:
        text = given.decode("latin-1")
        if _REQUEST_ID.match(text):
            return text
    return uuid.uuid4().hex[:16]


class TraceMiddleware:
    """ASGI middleware: request id, timing and one trace line per HTTP request."""

    def __init__(self, app: Any, log: TraceLog) -> None:
        self.app = app
        self.log = log

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        headers = dict(scope.get("headers") or ())
        request_id = new_request_id(headers.get(b"x-request-id"))
        state = scope.setdefault("state", {})
        state["request_id"] = request_id
        state["trace"] = {}
        started = time.perf_counter()
        status: list[int] = []
        written: list[bool] = []

        def write_line() -> None:
            if written:
                return
            written.append(True)
            client = scope.get("client")
            self.log.write({
                "v": TRACE_VERSION,
                "at": datetime.now(timezone.utc).isoformat(timespec="milliseconds"),
                "request_id": request_id,
                "method": scope.get("method"),
                "path": scope.get("path"),
                "status": status[0] if status else None,
                "latency_s": round(time.perf_counter() - started, 6),
                "client": client[0] if client else None,
                **state.get("trace", {}),
            })

        async def traced_send(message: dict[str, Any]) -> None:
            if message["type"] == "http.response.start":
                status.append(int(message["status"]))
                extra = [(b"x-request-id", request_id.encode())]
                message = {**message, "headers": list(message.get("headers") or ()) + extra}
            elif message["type"] == "http.response.body" and not message.get("more_body", False):
                write_line()  # before the last byte leaves: a client that has its answer finds its line
            await send(message)

        try:
            await self.app(scope, receive, traced_send)
        finally:
            write_line()  # a request that ended without a complete response
