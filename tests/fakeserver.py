"""A loopback OpenAI-compatible chat server that tests script reply by reply.

It speaks just enough of ``/v1/chat/completions`` and ``/v1/models`` for
litellm's ``openai/<name>`` + ``api_base`` path, binds 127.0.0.1 on a free
port, records every request (headers and JSON body) and answers each one from
a queue of ``FakeReply`` values or a responder function: canned text, latency,
429 with Retry-After, 5xx, a hang, a connection reset or malformed JSON, a
refusal in OpenAI's ``refusal`` field or a ``content_filter`` finish, an answer
that drips one byte at a time, an endless chunked answer, or one that declares a huge size.
"""

from __future__ import annotations

import json
import socket
import struct
import threading
import time
from collections import deque
from dataclasses import dataclass, field
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from typing import Any, Callable, Literal

Behaviour = Literal["reply", "error", "hang", "reset", "malformed", "drip", "endless", "huge"]


@dataclass(frozen=True)
class FakeReply:
    """What the server does with one request."""

    behaviour: Behaviour = "reply"
    text: str = ""
    status: int = 200
    headers: tuple[tuple[str, str], ...] = ()
    delay_s: float = 0.0
    prompt_tokens: int = 11
    completion_tokens: int = 7
    finish_reason: str = "stop"
    refusal: str | None = None
    """OpenAI's ``refusal`` field of the message (the content is then null)."""

    @classmethod
    def of(cls, text: str, *, delay_s: float = 0.0) -> "FakeReply":
        return cls(text=text, delay_s=delay_s)

    @classmethod
    def refused(cls, refusal: str = "I'm sorry, I can't assist with that request.") -> "FakeReply":
        """The model declines in OpenAI's ``refusal`` field."""
        return cls(refusal=refusal, completion_tokens=9)

    @classmethod
    def filtered(cls) -> "FakeReply":
        """``finish_reason: content_filter`` with no content (the provider's filter stopped it)."""
        return cls(finish_reason="content_filter", completion_tokens=0)

    @classmethod
    def rate_limited(cls, retry_after: float) -> "FakeReply":
        return cls(
            behaviour="error",
            status=429,
            headers=(("Retry-After", f"{retry_after:g}"),),
            text="rate limit reached",
        )

    @classmethod
    def server_error(cls, status: int = 500) -> "FakeReply":
        return cls(behaviour="error", status=status, text="internal error")

    @classmethod
    def unauthorized(cls) -> "FakeReply":
        return cls(behaviour="error", status=401, text="invalid api key")

    @classmethod
    def unauthorized_echoing_key(cls) -> "FakeReply":
        """401 whose message quotes the request's Authorization header, as OpenAI's does
        (``Incorrect API key provided: Bearer sk-...``)."""
        return cls(behaviour="error", status=401,
                   text="Incorrect API key provided: {authorization}. You can find your API key at "
                        "https://platform.example/account/api-keys.")

    @classmethod
    def hang(cls, seconds: float = 30.0) -> "FakeReply":
        return cls(behaviour="hang", delay_s=seconds)

    @classmethod
    def reset(cls) -> "FakeReply":
        return cls(behaviour="reset")

    @classmethod
    def malformed(cls) -> "FakeReply":
        return cls(behaviour="malformed")

    @classmethod
    def drip(cls, text: str, seconds_per_byte: float = 0.2) -> "FakeReply":
        """A good answer whose bytes arrive one at a time (every read is quick, the whole is slow)."""
        return cls(behaviour="drip", text=text, delay_s=seconds_per_byte)

    @classmethod
    def endless(cls) -> "FakeReply":
        """A chunked answer that never ends (it stops after 64 MiB, or when the client goes)."""
        return cls(behaviour="endless")

    @classmethod
    def huge(cls) -> "FakeReply":
        """An answer that declares 10 GB and then sends slowly."""
        return cls(behaviour="huge")


@dataclass
class ReceivedRequest:
    """One request as the server saw it."""

    method: str
    path: str
    headers: dict[str, str]
    """Header names in lower case."""
    body: dict[str, Any] | None
    raw: bytes
    at: float = field(default_factory=time.monotonic)

    @property
    def messages(self) -> list[dict[str, Any]]:
        return list((self.body or {}).get("messages", []))

    def all_text(self) -> str:
        """Every text part of every message, joined (images left out)."""
        out: list[str] = []
        for message in self.messages:
            content = message.get("content")
            if isinstance(content, str):
                out.append(content)
            elif isinstance(content, list):
                out.extend(p.get("text", "") for p in content if p.get("type") == "text")
        return "\n".join(out)

    def image_urls(self) -> list[str]:
        urls: list[str] = []
        for message in self.messages:
            content = message.get("content")
            if isinstance(content, list):
                urls.extend(
                    p["image_url"]["url"] for p in content if p.get("type") == "image_url"
                )
        return urls


Responder = Callable[[ReceivedRequest], FakeReply]


class FakeOpenAIServer:
    """Threaded loopback server; use as a context manager or start()/stop()."""

    def __init__(self, default: FakeReply | Responder | None = None) -> None:
        self.requests: list[ReceivedRequest] = []
        self._queue: deque[FakeReply] = deque()
        self._default: FakeReply | Responder = default or FakeReply.of("ok")
        self._lock = threading.Lock()
        self._stop_hangs = threading.Event()
        self.in_flight = 0
        self.peak_in_flight = 0
        """Most chat requests being answered at the same moment."""
        self._httpd: ThreadingHTTPServer | None = None
        self._thread: threading.Thread | None = None

    # -- scripting ---------------------------------------------------------
    def enqueue(self, *replies: FakeReply | str) -> None:
        """Answer the next requests with these, in order (then the default)."""
        with self._lock:
            for reply in replies:
                self._queue.append(FakeReply.of(reply) if isinstance(reply, str) else reply)

    def set_default(self, default: FakeReply | Responder | str) -> None:
        """What to answer once the queue is empty: a reply or a function of the request."""
        with self._lock:
            self._default = FakeReply.of(default) if isinstance(default, str) else default

    def _next_reply(self, request: ReceivedRequest) -> FakeReply:
        with self._lock:
            self.requests.append(request)
            if self._queue:
                return self._queue.popleft()
            default = self._default
        return default(request) if callable(default) else default

    @property
    def chat_requests(self) -> list[ReceivedRequest]:
        with self._lock:
            return [r for r in self.requests if r.path.endswith("/chat/completions")]

    # -- lifecycle ---------------------------------------------------------
    @property
    def port(self) -> int:
        assert self._httpd is not None, "server not started"
        return int(self._httpd.server_address[1])

    @property
    def url(self) -> str:
        """The ``api_base`` to give litellm."""
        return f"http://127.0.0.1:{self.port}/v1"

    def start(self) -> "FakeOpenAIServer":
        server = self

        class Handler(_Handler):
            owner = server

        self._stop_hangs.clear()
        self._httpd = ThreadingHTTPServer(("127.0.0.1", 0), Handler)
        self._httpd.daemon_threads = True
        self._thread = threading.Thread(target=self._httpd.serve_forever, daemon=True)
        self._thread.start()
        return self

    def stop(self) -> None:
        self._stop_hangs.set()
        if self._httpd is not None:
            self._httpd.shutdown()
            self._httpd.server_close()
            self._httpd = None

    def __enter__(self) -> "FakeOpenAIServer":
        return self.start()

    def __exit__(self, *exc: object) -> None:
        self.stop()


def completion_body(text: str, model: str, reply: FakeReply, n: int) -> dict[str, Any]:
    return {
        "id": f"chatcmpl-fake-{n}",
        "object": "chat.completion",
        "created": 1_700_000_000,
        "model": model,
        "choices": [
            {
                "index": 0,
                "message": {"role": "assistant", "content": text or None, "refusal": reply.refusal}
                if reply.refusal is not None or reply.finish_reason != "stop"
                else {"role": "assistant", "content": text},
                "finish_reason": reply.finish_reason,
            }
        ],
        "usage": {
            "prompt_tokens": reply.prompt_tokens,
            "completion_tokens": reply.completion_tokens,
            "total_tokens": reply.prompt_tokens + reply.completion_tokens,
        },
    }


class _Handler(BaseHTTPRequestHandler):
    owner: FakeOpenAIServer
    protocol_version = "HTTP/1.1"

    def log_message(self, format: str, *args: Any) -> None:  # noqa: A002 - stdlib name
        return  # keep test output quiet

    def _send_json(self, status: int, payload: Any, headers: tuple[tuple[str, str], ...] = ()) -> None:
        data = json.dumps(payload).encode()
        self.send_response(status)
        self.send_header("Content-Type", "application/json")
        self.send_header("Content-Length", str(len(data)))
        for name, value in headers:
            self.send_header(name, value)
        self.end_headers()
        self.wfile.write(data)

    def do_GET(self) -> None:  # noqa: N802 - stdlib name
        if self.path.rstrip("/").endswith("/models"):
            self._send_json(200, {"object": "list", "data": [{"id": "fake", "object": "model"}]})
        else:
            self._send_json(404, {"error": {"message": "not found"}})

    def do_POST(self) -> None:  # noqa: N802 - stdlib name
        length = int(self.headers.get("Content-Length") or 0)
        raw = self.rfile.read(length) if length else b""
        try:
            body = json.loads(raw) if raw else None
        except ValueError:
            body = None
        request = ReceivedRequest(
            method="POST", path=self.path, headers={k.lower(): v for k, v in self.headers.items()},
            body=body, raw=raw,
        )
        if not self.path.rstrip("/").endswith("/chat/completions"):
            self._send_json(404, {"error": {"message": "not found"}})
            return
        owner = self.owner
        with owner._lock:
            owner.in_flight += 1
            owner.peak_in_flight = max(owner.peak_in_flight, owner.in_flight)
        try:
            self._answer(owner, request, body)
        finally:
            with owner._lock:
                owner.in_flight -= 1

    def _answer(self, owner: "FakeOpenAIServer", request: ReceivedRequest, body: Any) -> None:
        reply = owner._next_reply(request)
        n = len(owner.requests)
        if reply.behaviour == "hang":
            owner._stop_hangs.wait(reply.delay_s)
            self.close_connection = True
            return
        if reply.delay_s:
            owner._stop_hangs.wait(reply.delay_s)
        if reply.behaviour == "reset":
            # SO_LINGER with a zero timeout turns close() into a TCP RST.
            self.connection.setsockopt(
                socket.SOL_SOCKET, socket.SO_LINGER, struct.pack("ii", 1, 0)
            )
            self.connection.close()
            self.close_connection = True
            return
        if reply.behaviour == "malformed":
            data = b'{"id": "chatcmpl-broken", "choices": [{"message": '
            self.send_response(200)
            self.send_header("Content-Type", "application/json")
            self.send_header("Content-Length", str(len(data)))
            self.end_headers()
            self.wfile.write(data)
            return
        if reply.behaviour in ("drip", "endless", "huge"):
            self._misbehave(owner, reply, (body or {}).get("model", "fake"), n)
            return
        if reply.behaviour == "error":
            kind = "rate_limit_error" if reply.status == 429 else "server_error"
            text = reply.text.replace("{authorization}", request.headers.get("authorization", ""))
            self._send_json(
                reply.status,
                {"error": {"message": text, "type": kind, "code": reply.status}},
                reply.headers,
            )
            return
        model = (body or {}).get("model", "fake")
        self._send_json(200, completion_body(reply.text, model, reply, n), reply.headers)

    def _misbehave(self, owner: "FakeOpenAIServer", reply: FakeReply, model: str, n: int) -> None:
        """Drip, endless or huge answers: each write is quick, the answer never is."""
        self.close_connection = True
        self.send_response(200)
        self.send_header("Content-Type", "application/json")
        try:
            if reply.behaviour == "endless":
                self.send_header("Transfer-Encoding", "chunked")
                self.end_headers()
                chunk = b"x" * 65536
                for _ in range(1024):  # 64 MiB at most
                    if owner._stop_hangs.is_set():
                        break
                    self.wfile.write(b"%x\r\n%s\r\n" % (len(chunk), chunk))
                return
            if reply.behaviour == "huge":
                self.send_header("Content-Length", str(10 * 1024 ** 3))
                self.end_headers()
                while not owner._stop_hangs.wait(0.05):
                    self.wfile.write(b" " * 1024)
                return
            data = json.dumps(completion_body(reply.text, model, reply, n)).encode()
            self.send_header("Content-Length", str(len(data)))
            self.end_headers()
            for i in range(len(data)):
                if owner._stop_hangs.wait(reply.delay_s):
                    break
                self.wfile.write(data[i:i + 1])
                self.wfile.flush()
        except OSError:
            return  # the client went away: what a bounded client does

def stochastic(texts: list[str], *, delay_s: float = 0.0, seed: int | None = None) -> Responder:
    """A responder that answers each request with one of ``texts`` at random (a stochastic VLM:
    the same prompt gets different answers). ``seed=None`` draws a fresh seed per server."""
    import random

    rng = random.Random(seed)
    lock = threading.Lock()

    def reply(request: ReceivedRequest) -> FakeReply:
        with lock:
            text = rng.choice(texts)
        return FakeReply.of(text, delay_s=delay_s)

    return reply
