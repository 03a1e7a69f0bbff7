"""Loopback fakes of the Anthropic Messages and Gemini generateContent APIs, native bodies and all.

``NativeFakeServer`` binds 127.0.0.1 on a free port, records every request and
answers each POST with the JSON body its ``answer`` function returns for it.
``anthropic_message`` and ``gemini_response`` build the bodies those providers
really send (a refusal, a safety block, a blocked prompt, or plain text), so
tests see what litellm makes of each provider's own answer. OpenAI's refusal
field and ``content_filter`` go through ``tests.fakeserver`` instead.
"""

from __future__ import annotations

import json
import threading
from dataclasses import dataclass
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from typing import Any, Callable


@dataclass(frozen=True)
class NativeRequest:
    path: str
    body: dict[str, Any]


def anthropic_message(text: str = "", *, stop_reason: str = "end_turn", model: str = "claude-fake") -> dict[str, Any]:
    """A Messages API answer; ``stop_reason="refusal"`` is Claude declining."""
    content = [{"type": "text", "text": text}] if text else []
    return {"id": "msg_fake", "type": "message", "role": "assistant", "model": model, "content": content,
            "stop_reason": stop_reason, "stop_sequence": None, "usage": {"input_tokens": 12, "output_tokens": 3}}


def gemini_response(text: str = "", *, finish_reason: str = "STOP", block_reason: str | None = None) -> dict[str, Any]:
    """A generateContent answer: text, a candidate stopped for ``finish_reason`` (``SAFETY``), or a
    prompt blocked with ``block_reason`` (no candidates at all)."""
    usage = {"promptTokenCount": 12, "candidatesTokenCount": 3 if text else 0, "totalTokenCount": 15}
    if block_reason is not None:
        return {"promptFeedback": {"blockReason": block_reason, "safetyRatings": [
            {"category": "HARM_CATEGORY_DANGEROUS_CONTENT", "probability": "HIGH"}]}, "usageMetadata": usage}
    candidate: dict[str, Any] = {"finishReason": finish_reason, "index": 0}
    if text:
        candidate["content"] = {"parts": [{"text": text}], "role": "model"}
    if finish_reason == "SAFETY":
        candidate["safetyRatings"] = [{"category": "HARM_CATEGORY_DANGEROUS_CONTENT", "probability": "HIGH",
                                       "blocked": True}]
    return {"candidates": [candidate], "usageMetadata": usage, "modelVersion": "gemini-fake"}


class NativeFakeServer:
    """Answers every POST with ``answer(request)`` as JSON; a context manager."""

    def __init__(self, answer: Callable[[NativeRequest], dict[str, Any]]) -> None:
        self.answer = answer
        self.requests: list[NativeRequest] = []
        self._lock = threading.Lock()
        self._httpd: ThreadingHTTPServer | None = None

    @property
    def url(self) -> str:
        assert self._httpd is not None, "server not started"
        return f"http://127.0.0.1:{self._httpd.server_address[1]}"

    def __enter__(self) -> "NativeFakeServer":
        owner = self

        class Handler(BaseHTTPRequestHandler):
            protocol_version = "HTTP/1.1"

            def log_message(self, format: str, *args: Any) -> None:  # noqa: A002 - stdlib name
                return

            def do_POST(self) -> None:  # noqa: N802 - stdlib name
                raw = self.rfile.read(int(self.headers.get("Content-Length") or 0))
                request = NativeRequest(path=self.path, body=json.loads(raw or b"{}"))
                with owner._lock:
                    owner.requests.append(request)
                data = json.dumps(owner.answer(request)).encode()
                self.send_response(200)
                self.send_header("Content-Type", "application/json")
                self.send_header("Content-Length", str(len(data)))
                self.end_headers()
                self.wfile.write(data)

        self._httpd = ThreadingHTTPServer(("127.0.0.1", 0), Handler)
        self._httpd.daemon_threads = True
        threading.Thread(target=self._httpd.serve_forever, daemon=True).start()
        return self

    def __exit__(self, *exc: object) -> None:
        if self._httpd is not None:
            self._httpd.shutdown()
            self._httpd.server_close()
            self._httpd = None
