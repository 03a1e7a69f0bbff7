"""The ``scripted`` provider: fixed replies for tests, from a list or a file.

Replies are a list (used in order by every stage) or a mapping from stage id
or stage spec name to a list. Each reply is a string, a callable of the
request returning a string, or an exception instance to raise. Files are YAML
or JSON of the same shapes. It is never cached: its answer depends on how
many replies were used, which no request key can capture.
"""

from __future__ import annotations

import os
import threading
from pathlib import Path
from typing import Callable, Mapping, Sequence, Union

from lera_flow.errors import UsageError
from lera_flow.router.request import CompletionRequest, ProviderReply

Reply = Union[str, Callable[[CompletionRequest], str], BaseException]
Replies = Union[Sequence[Reply], Mapping[str, Sequence[Reply]]]


def load_replies(path: str | os.PathLike[str]) -> Replies:
    """Replies from a YAML or JSON file: a list of strings, or stage -> list of strings."""
    from lera_flow.errors import ConfigError
    from lera_flow.yaml_source import load_yaml_source

    source = Path(path)
    data = load_yaml_source(source, error=ConfigError).data  # JSON is read as YAML too
    if isinstance(data, list) and all(isinstance(r, str) for r in data):
        return data
    if isinstance(data, dict) and all(
        isinstance(k, str) and isinstance(v, list) and all(isinstance(r, str) for r in v)
        for k, v in data.items()
    ):
        return data
    raise UsageError(f"{source}: expected a list of strings or a mapping stage -> list of strings")


class ScriptedProvider:
    """Replies in order; ``cycle=True`` starts over instead of failing when they run out."""

    cacheable = False
    local = True

    def __init__(self, replies: Replies, *, cycle: bool = False) -> None:
        self._by_stage: dict[str, list[Reply]] | None
        self._all: list[Reply] | None
        if isinstance(replies, Mapping):
            self._by_stage, self._all = {k: list(v) for k, v in replies.items()}, None
        else:
            self._by_stage, self._all = None, list(replies)
        self._cycle = cycle
        self._used: dict[str, int] = {}
        self._lock = threading.Lock()
        self.requests: list[CompletionRequest] = []
        """Every request received, in order (tests read the follow-up messages here)."""

    @classmethod
    def from_file(cls, path: str | os.PathLike[str], *, cycle: bool = False) -> "ScriptedProvider":
        return cls(load_replies(path), cycle=cycle)

    def _next(self, request: CompletionRequest) -> Reply:
        if self._all is not None:
            queue, name = self._all, "*"
        else:
            assert self._by_stage is not None
            name = request.stage if request.stage in self._by_stage else request.stage_spec
            if name not in self._by_stage:
                raise UsageError(
                    f"scripted provider has no replies for stage {request.stage!r} "
                    f"(spec {request.stage_spec!r}); it has: {', '.join(self._by_stage)}"
                )
            queue = self._by_stage[name]
        used = self._used.get(name, 0)
        if used >= len(queue):
            if not (self._cycle and queue):
                raise UsageError(
                    f"scripted provider ran out of replies at stage {request.stage!r} "
                    f"after {used} replies"
                )
            used = 0
        self._used[name] = used + 1
        return queue[used]

    def complete(self, request: CompletionRequest, *, provider: str = "scripted") -> ProviderReply:
        with self._lock:
            self.requests.append(request)
            reply = self._next(request)
        if isinstance(reply, BaseException):
            raise reply
        text = reply(request) if callable(reply) else reply
        return ProviderReply(text=text, model_id="scripted", cost_usd=0.0)
