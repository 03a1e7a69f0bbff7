"""Loopback fakes of each provider family's native HTTP API, for tests of the wire.

``ProviderFake("anthropic")`` binds 127.0.0.1 on a free port and answers the
family's own endpoint in its own JSON (OpenAI and compatible servers, Azure
OpenAI, Anthropic Messages, Gemini generateContent, Ollama generate and chat).
Every request is recorded with its texts, its images decoded to bytes from the
family's native form and its settings read from the family's own fields.
Scripted replies: text, a 429 carrying the family's own delay, a quota error,
or a function of the request.
"""

from __future__ import annotations

import base64
import json
import threading
import time
from collections import deque
from dataclasses import dataclass, field
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from typing import Any, Callable
from urllib.parse import parse_qs, urlsplit

FAMILIES = ("openai", "openai-compatible", "azure", "anthropic", "gemini", "ollama", "ollama_chat")


@dataclass(frozen=True)
class Reply:
    """What the fake does with one request: answer ``text``, or fail."""

    text: str = ""
    kind: str = "answer"
    """``answer``, ``rate_limited`` (429 with the family's delay), ``quota``, ``not_found``."""
    delay_s: float = 1.0
    prompt_tokens: int = 12
    completion_tokens: int = 5


def rate_limited(delay_s: float) -> Reply:
    return Reply(kind="rate_limited", delay_s=delay_s)


def quota() -> Reply:
    return Reply(kind="quota")


@dataclass
class WireRequest:
    """One request as the fake read it, in family-neutral terms."""

    path: str
    query: dict[str, list[str]]
    headers: dict[str, str]
    body: dict[str, Any]
    texts: list[str]
    images: list[bytes]
    max_tokens: int | None
    temperature: float | None
    at: float = field(default_factory=time.monotonic)

    def all_text(self) -> str:
        return "\n".join(self.texts)


def _b64(data: str) -> bytes:
    return base64.b64decode(data, validate=True)


def _openai_parts(messages: list[dict[str, Any]]) -> tuple[list[str], list[bytes]]:
    texts: list[str] = []
    images: list[bytes] = []
    for message in messages:
        content = message.get("content")
        if isinstance(content, str):
            texts.append(content)
            continue
        for part in content or []:
            if part.get("type") == "text":
                texts.append(part["text"])
            elif part.get("type") == "image_url":
                url = part["image_url"]["url"] if isinstance(part["image_url"], dict) else part["image_url"]
                assert url.startswith("data:image/png;base64,"), url[:40]
                images.append(_b64(url.partition(",")[2]))
    return texts, images


def _read_openai(body: dict[str, Any]) -> tuple[list[str], list[bytes], int | None, float | None]:
    texts, images = _openai_parts(body.get("messages", []))
    return texts, images, body.get("max_tokens", body.get("max_completion_tokens")), body.get("temperature")


def _read_anthropic(body: dict[str, Any]) -> tuple[list[str], list[bytes], int | None, float | None]:
    texts: list[str] = []
    images: list[bytes] = []
    system = body.get("system")
    if isinstance(system, str):
        texts.append(system)
    elif isinstance(system, list):
        texts.extend(p["text"] for p in system if p.get("type") == "text")
    for message in body.get("messages", []):
        content = message.get("content")
        if isinstance(content, str):
            texts.append(content)
            continue
        for part in content:
            if part.get("type") == "text":
                texts.append(part["text"])
            elif part.get("type") == "image":
                source = part["source"]
                assert source["type"] == "base64" and source["media_type"] == "image/png", source.get("type")
                images.append(_b64(source["data"]))
    return texts, images, body.get("max_tokens"), body.get("temperature")


def _read_gemini(body: dict[str, Any]) -> tuple[list[str], list[bytes], int | None, float | None]:
    texts: list[str] = []
    images: list[bytes] = []
    system = body.get("system_instruction") or body.get("systemInstruction") or {}
    texts.extend(p["text"] for p in system.get("parts", []) if "text" in p)
    for content in body.get("contents", []):
        for part in content.get("parts", []):
            if "text" in part:
                texts.append(part["text"])
            inline = part.get("inline_data") or part.get("inlineData")
            if inline:
                assert (inline.get("mime_type") or inline.get("mimeType")) == "image/png"
                images.append(_b64(inline["data"]))
    config = body.get("generationConfig") or body.get("generation_config") or {}
    return texts, images, config.get("maxOutputTokens", config.get("max_output_tokens")), config.get("temperature")


def _read_ollama(body: dict[str, Any]) -> tuple[list[str], list[bytes], int | None, float | None]:
    texts: list[str] = []
    images: list[bytes] = []
    if "prompt" in body:  # /api/generate
        if body.get("system"):
            texts.append(body["system"])
        texts.append(body["prompt"])
        images.extend(_b64(i) for i in body.get("images") or [])
    for message in body.get("messages", []):  # /api/chat
        texts.append(message.get("content", ""))
        images.extend(_b64(i) for i in message.get("images") or [])
    options = body.get("options") or {}
    return texts, images, options.get("num_predict"), options.get("temperature")


def _openai_answer(reply: Reply, model: str) -> dict[str, Any]:
    return {
        "id": "chatcmpl-fake", "object": "chat.completion", "created": 1_700_000_000, "model": model,
        "choices": [{"index": 0, "message": {"role": "assistant", "content": reply.text}, "finish_reason": "stop"}],
        "usage": {"prompt_tokens": reply.prompt_tokens, "completion_tokens": reply.completion_tokens,
                  "total_tokens": reply.prompt_tokens + reply.completion_tokens},
    }


def _anthropic_answer(reply: Reply, model: str) -> dict[str, Any]:
    return {
        "id": "msg_fake", "type": "message", "role": "assistant", "model": model,
        "content": [{"type": "text", "text": reply.text}], "stop_reason": "end_turn", "stop_sequence": None,
        "usage": {"input_tokens": reply.prompt_tokens, "output_tokens": reply.completion_tokens},
    }


def _gemini_answer(reply: Reply, model: str) -> dict[str, Any]:
    return {
        "candidates": [{"content": {"parts": [{"text": reply.text}], "role": "model"},
                        "finishReason": "STOP", "index": 0}],
        "usageMetadata": {"promptTokenCount": reply.prompt_tokens, "candidatesTokenCount": reply.completion_tokens,
                          "totalTokenCount": reply.prompt_tokens + reply.completion_tokens},
        "modelVersion": model,
    }


def _ollama_answer(reply: Reply, model: str, chat: bool) -> dict[str, Any]:
    answer: dict[str, Any] = {"model": model, "created_at": "2026-01-01T00:00:00Z", "done": True,
                              "done_reason": "stop", "prompt_eval_count": reply.prompt_tokens,
                              "eval_count": reply.completion_tokens}
    if chat:
        answer["message"] = {"role": "assistant", "content": reply.text}
    else:
        answer["response"] = reply.text
    return answer


@dataclass(frozen=True)
class _Family:
    endpoint: Callable[[str], bool]
    read: Callable[[dict[str, Any]], tuple[list[str], list[bytes], int | None, float | None]]
    answer: Callable[[Reply, str], dict[str, Any]]
    base_suffix: str
    """What the fake's ``url`` adds to the host (the documented ``--api-base`` form)."""


_SPEC: dict[str, _Family] = {
    "openai": _Family(lambda p: p == "/v1/chat/completions", _read_openai, _openai_answer, "/v1"),
    "openai-compatible": _Family(lambda p: p == "/v1/chat/completions", _read_openai, _openai_answer, "/v1"),
    "azure": _Family(lambda p: p.startswith("/openai/deployments/") and p.endswith("/chat/completions"),
                     _read_openai, _openai_answer, ""),
    "anthropic": _Family(lambda p: p == "/v1/messages", _read_anthropic, _anthropic_answer, ""),
    "gemini": _Family(lambda p: p.startswith("/v1beta/models/") and p.endswith(":generateContent"),
                      _read_gemini, _gemini_answer, "/v1beta"),
    "ollama": _Family(lambda p: p == "/api/generate", _read_ollama,
                      lambda r, m: _ollama_answer(r, m, chat=False), ""),
    "ollama_chat": _Family(lambda p: p == "/api/chat", _read_ollama,
                           lambda r, m: _ollama_answer(r, m, chat=True), ""),
}


def _error(family: str, reply: Reply) -> tuple[int, dict[str, Any], list[tuple[str, str]]]:
    """Status, body and headers of a failure, each family in its own words."""
    if reply.kind == "not_found":
        return 404, {"error": {"message": "not found"}}, []
    if reply.kind == "quota":
        if family == "anthropic":
            return 400, {"type": "error", "error": {"type": "invalid_request_error", "message":
                         "Your credit balance is too low to access the Anthropic API."}}, []
        return 429, {"error": {"message": "You exceeded your current quota, please check your plan and billing "
                               "details.", "type": "insufficient_quota", "param": None,
                               "code": "insufficient_quota"}}, []
    seconds = f"{reply.delay_s:g}"
    if family == "gemini":  # the delay is only in the body
        return 429, {"error": {"code": 429, "status": "RESOURCE_EXHAUSTED", "message":
                     "You exceeded your current quota, please check your plan and billing details.",
                     "details": [{"@type": "type.googleapis.com/google.rpc.RetryInfo",
                                  "retryDelay": f"{seconds}s"}]}}, []
    if family == "anthropic":
        return 429, {"type": "error", "error": {"type": "rate_limit_error", "message": "rate limited"}}, \
            [("retry-after", seconds)]
    if family == "azure":
        return 429, {"error": {"code": "429", "message": "Requests have exceeded the rate limit."}}, \
            [("retry-after-ms", str(int(reply.delay_s * 1000)))]
    return 429, {"error": {"message": "rate limit reached", "type": "rate_limit_error"}}, \
        [("Retry-After", seconds)]


class ProviderFake:
    """A threaded loopback server for one provider family; a context manager."""

    def __init__(self, family: str, default: Reply | str | Callable[[WireRequest], Reply] = "ok") -> None:
        assert family in _SPEC, family
        self.family = family
        self.requests: list[WireRequest] = []
        self.other_requests: list[str] = []
        """Paths that were not the family's endpoint (answered 404)."""
        self.side_requests: list[str] = []
        """Requests the family's client makes besides the call (Ollama's ``/api/show``)."""
        self._queue: deque[Reply] = deque()
        self._default: Reply | Callable[[WireRequest], Reply] = Reply(text=default) if isinstance(default, str) \
            else default
        self._lock = threading.Lock()
        self._httpd: ThreadingHTTPServer | None = None

    def enqueue(self, *replies: Reply | str) -> None:
        with self._lock:
            self._queue.extend(Reply(text=r) if isinstance(r, str) else r for r in replies)

    def set_default(self, default: Reply | str | Callable[[WireRequest], Reply]) -> None:
        """What to answer once the queue is empty: a reply, or a function of the request."""
        with self._lock:
            self._default = Reply(text=default) if isinstance(default, str) else default

    @property
    def host(self) -> str:
        assert self._httpd is not None, "not started"
        return f"http://127.0.0.1:{self._httpd.server_address[1]}"

    @property
    def url(self) -> str:
        """The documented ``--api-base`` of this family at the fake."""
        return self.host + _SPEC[self.family].base_suffix

    def start(self) -> "ProviderFake":
        owner = self

        class Handler(_Handler):
            fake = owner

        self._httpd = ThreadingHTTPServer(("127.0.0.1", 0), Handler)
        self._httpd.daemon_threads = True
        threading.Thread(target=self._httpd.serve_forever, daemon=True).start()
        return self

    def stop(self) -> None:
        if self._httpd is not None:
            self._httpd.shutdown()
            self._httpd.server_close()
            self._httpd = None

    def __enter__(self) -> "ProviderFake":
        return self.start()

    def __exit__(self, *exc: object) -> None:
        self.stop()

    def _next(self, request: WireRequest) -> Reply:
        with self._lock:
            self.requests.append(request)
            reply = self._queue.popleft() if self._queue else self._default
        return reply(request) if callable(reply) else reply


class _Handler(BaseHTTPRequestHandler):
    fake: ProviderFake
    protocol_version = "HTTP/1.1"

    def log_message(self, format: str, *args: Any) -> None:  # noqa: A002 - stdlib name
        return

    def _send(self, status: int, payload: Any, headers: list[tuple[str, str]] = ()) -> None:  # type: ignore[assignment]
        data = json.dumps(payload).encode()
        self.send_response(status)
        self.send_header("Content-Type", "application/json")
        self.send_header("Content-Length", str(len(data)))
        for name, value in headers:
            self.send_header(name, value)
        self.end_headers()
        self.wfile.write(data)

    def do_GET(self) -> None:  # noqa: N802 - stdlib name
        self.fake.other_requests.append("GET " + self.path)
        self._send(404, {"error": {"message": "not found"}})

    def do_POST(self) -> None:  # noqa: N802 - stdlib name
        fake = self.fake
        spec = _SPEC[fake.family]
        raw = self.rfile.read(int(self.headers.get("Content-Length") or 0))
        parts = urlsplit(self.path)
        if parts.path == "/api/show" and fake.family.startswith("ollama"):  # litellm asks for model facts
            with fake._lock:
                fake.side_requests.append("POST " + self.path)
            self._send(200, {"details": {}, "model_info": {}, "capabilities": ["completion", "vision"]})
            return
        if not spec.endpoint(parts.path):
            with fake._lock:
                fake.other_requests.append("POST " + self.path)
            self._send(404, {"error": {"message": f"no route {parts.path}"}})
            return
        body = json.loads(raw or b"{}")
        texts, images, max_tokens, temperature = spec.read(body)
        request = WireRequest(path=parts.path, query=parse_qs(parts.query),
                              headers={k.lower(): v for k, v in self.headers.items()}, body=body,
                              texts=texts, images=images, max_tokens=max_tokens, temperature=temperature)
        reply = fake._next(request)
        if reply.kind != "answer":
            self._send(*_error(fake.family, reply))
            return
        model = body.get("model") or parts.path.rpartition("/")[2].partition(":")[0] or "fake"
        self._send(200, spec.answer(reply, model))
