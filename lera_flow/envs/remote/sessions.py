"""The environment server's sessions: one environment instance per client, used one call at a time.

``Sessions.create()`` builds an instance with the factory (at most
``max_sessions``; when full, the longest-idle session past ``idle_timeout_s``
makes room, else ``ServiceBusy``). ``Sessions.use(id)`` holds that instance's
lock for one call; an unknown id is a 404 ``UsageError``, which tells the
client that the server restarted or dropped it.
"""

from __future__ import annotations

import threading
import time
import uuid
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import Callable, Iterator

from lera_flow.envs.base import Environment
from lera_flow.errors import ServiceBusy, UsageError


@dataclass
class Session:
    env: Environment
    lock: threading.Lock = field(default_factory=threading.Lock)
    last_used: float = field(default_factory=time.monotonic)


class Sessions:
    def __init__(self, factory: Callable[[], Environment], *, max_sessions: int, idle_timeout_s: float) -> None:
        self._factory = factory
        self.max_sessions = max_sessions
        self.idle_timeout_s = idle_timeout_s
        self._sessions: dict[str, Session] = {}
        self._lock = threading.Lock()

    def __len__(self) -> int:
        return len(self._sessions)

    def create(self) -> str:
        with self._lock:
            if len(self._sessions) >= self.max_sessions:
                self._evict_idle()
            if len(self._sessions) >= self.max_sessions:
                raise ServiceBusy(f"all {self.max_sessions} sessions are in use (--max-sessions)",
                                  retry_after_s=self.idle_timeout_s)
            key = uuid.uuid4().hex
            self._sessions[key] = Session(env=self._factory())
        return key

    def _evict_idle(self) -> None:
        now = time.monotonic()
        idle = [(s.last_used, key) for key, s in self._sessions.items()
                if now - s.last_used >= self.idle_timeout_s and not s.lock.locked()]
        if idle:
            self._drop(min(idle)[1])

    def _drop(self, key: str) -> None:
        session = self._sessions.pop(key, None)
        if session is not None:
            session.env.close()

    @contextmanager
    def use(self, key: str) -> Iterator[Environment]:
        session = self._sessions.get(key)
        if session is None:
            error = UsageError(f"unknown session {key[:12]!r}: it ended, was dropped as idle, "
                               "or the server restarted; start a new one")
            error.http_status = 404  # type: ignore[attr-defined]
            raise error
        with session.lock:
            session.last_used = time.monotonic()
            yield session.env
            session.last_used = time.monotonic()

    def close(self, key: str) -> None:
        with self._lock:
            self._drop(key)

    def close_all(self) -> None:
        with self._lock:
            for key in list(self._sessions):
                self._drop(key)
