"""A loopback environment server that misbehaves on purpose, for the remote client's bounds.

It answers ``GET /v1/env`` (with the action schema's name, and its text when a test
gives one), ``POST /v1/sessions`` (with whatever session id a
test gives it) and ``DELETE /v1/sessions/{id}`` (it records each), and answers
``POST .../reset`` by ``behaviour``: a good ``Task``, an answer that drips one
byte at a time, an endless chunked answer, or one that declares 10 GB.
"""

from __future__ import annotations

import json
import threading
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from typing import Any

from tests.agent.fake_env import FakeEnv


class HostileEnvServer:
    def __init__(self, *, session: str = "s1", behaviour: str = "ok", action_schema: str = "tabletop",
                 action_schema_yaml: str | None = None, endless_mib: int = 96) -> None:
        self.session, self.behaviour, self.action_schema = session, behaviour, action_schema
        self.action_schema_yaml = action_schema_yaml
        self.endless_mib = endless_mib
        self.deleted: list[str] = []
        self.stop_event = threading.Event()
        self._httpd: ThreadingHTTPServer | None = None

    @property
    def url(self) -> str:
        assert self._httpd is not None
        return f"http://127.0.0.1:{self._httpd.server_address[1]}"

    def __enter__(self) -> "HostileEnvServer":
        owner = self

        class Handler(_Handler):
            server_owner = owner

        self._httpd = ThreadingHTTPServer(("127.0.0.1", 0), Handler)
        self._httpd.daemon_threads = True
        threading.Thread(target=self._httpd.serve_forever, daemon=True).start()
        return self

    def __exit__(self, *exc: object) -> None:
        self.stop_event.set()
        assert self._httpd is not None
        self._httpd.shutdown()
        self._httpd.server_close()


class _Handler(BaseHTTPRequestHandler):
    server_owner: HostileEnvServer
    protocol_version = "HTTP/1.1"

    def log_message(self, format: str, *args: Any) -> None:  # noqa: A002 - stdlib name
        return

    def _json(self, status: int, payload: Any) -> None:
        data = json.dumps(payload).encode()
        self.send_response(status)
        self.send_header("Content-Type", "application/json")
        self.send_header("Content-Length", str(len(data)))
        self.end_headers()
        self.wfile.write(data)

    def do_GET(self) -> None:  # noqa: N802 - stdlib name
        owner = self.server_owner
        if self.path == "/v1/env":
            info = {"protocol": 1, "name": "hostile", "action_schema": owner.action_schema}
            if owner.action_schema_yaml is not None:
                info["action_schema_yaml"] = owner.action_schema_yaml
            self._json(200, info)
        else:
            self._json(404, {"error": {"type": "UsageError", "message": "no such route"}})

    def do_DELETE(self) -> None:  # noqa: N802 - stdlib name
        self.server_owner.deleted.append(self.path.rsplit("/", 1)[-1])
        self.send_response(204)
        self.send_header("Content-Length", "0")
        self.end_headers()

    def do_POST(self) -> None:  # noqa: N802 - stdlib name
        owner = self.server_owner
        length = int(self.headers.get("Content-Length") or 0)
        if length:
            self.rfile.read(length)
        if self.path == "/v1/sessions":
            self._json(201, {"session": owner.session})
            return
        task = FakeEnv().reset(1, 0).model_dump(mode="json")
        if owner.behaviour == "ok":
            self._json(200, task)
            return
        self.close_connection = True
        self.send_response(200)
        self.send_header("Content-Type", "application/json")
        try:
            if owner.behaviour == "drip":
                data = json.dumps(task).encode()
                self.send_header("Content-Length", str(len(data)))
                self.end_headers()
                for i in range(len(data)):
                    if owner.stop_event.wait(0.2):
                        return
                    self.wfile.write(data[i:i + 1])
                    self.wfile.flush()
            elif owner.behaviour == "endless":
                self.send_header("Transfer-Encoding", "chunked")
                self.end_headers()
                chunk = b" " * (1024 * 1024)
                for _ in range(owner.endless_mib):
                    if owner.stop_event.is_set():
                        return
                    self.wfile.write(b"%x\r\n%s\r\n" % (len(chunk), chunk))
            elif owner.behaviour == "huge":
                self.send_header("Content-Length", str(10 * 1024 ** 3))
                self.end_headers()
                while not owner.stop_event.wait(0.05):
                    self.wfile.write(b" " * 1024)
        except OSError:
            return  # the client went away
