"""The environment server's sessions: one environment instance per client, used one call at a time.

``Sessions.create()`` builds an instance with the factory (at most
``max_sessions``; when full, the longest-idle session past ``idle_timeout_s``
makes room, else ``ServiceBusy``). ``Sessions.use(id)`` holds that instance's
lock for one call; an unknown id is a 404 ``UsageError``, which tells the
client that the server restarted or dropped it. A session ended while a call
holds it (a client that timed out deletes it) is gone at once and closed when
that call ends. A session whose client renews it (``renew``, the heartbeat) is
leased: ``reap()`` ends it once ``lease_s`` passes without a renewal or a call
(its client died), and it is never dropped as merely idle.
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
    renewed: float | None = None
    """When its client last renewed it or made a call; None: its client never renewed it
    (a client without heartbeats), so only the idle rule applies."""
    ended: bool = False
    """Dropped: no new call may use it; the last call out closes the environment."""
    closed: bool = False


class Sessions:
    def __init__(self, factory: Callable[[], Environment], *, max_sessions: int, idle_timeout_s: float,
                 lease_s: float | None = None) -> None:
        self._factory = factory
        self.max_sessions = max_sessions
        self.idle_timeout_s = idle_timeout_s
        self.lease_s = lease_s
        self._sessions: dict[str, Session] = {}
        self._lock = threading.Lock()

    def __len__(self) -> int:
        return len(self._sessions)

    def create(self) -> str:
        with self._lock:
            if len(self._sessions) >= self.max_sessions:
                self._reap_expired()
            if len(self._sessions) >= self.max_sessions:
                self._evict_idle()
            if len(self._sessions) >= self.max_sessions:
                raise ServiceBusy(f"all {self.max_sessions} sessions are in use (--max-sessions)",
                                  retry_after_s=min(self.idle_timeout_s, self.lease_s or self.idle_timeout_s))
            key = uuid.uuid4().hex
            self._sessions[key] = Session(env=self._factory())
        return key

    def _evict_idle(self) -> None:
        now = time.monotonic()
        idle = [(s.last_used, key) for key, s in self._sessions.items()
                if now - s.last_used >= self.idle_timeout_s and not s.lock.locked() and s.renewed is None]
        if idle:
            self._drop(min(idle)[1])

    def renew(self, key: str) -> None:
        """The client of session ``key`` is alive (its heartbeat); it holds no call lock."""
        session = self._sessions.get(key)
        if session is None or session.ended:
            raise self._unknown(key)
        session.renewed = time.monotonic()

    def reap(self) -> int:
        """End every leased session whose client missed its lease (none while a call holds it);
        the number ended."""
        with self._lock:
            return self._reap_expired()

    def _reap_expired(self) -> int:
        if self.lease_s is None:
            return 0
        now = time.monotonic()
        expired = [key for key, s in self._sessions.items()
                   if s.renewed is not None and now - s.renewed > self.lease_s and not s.lock.locked()]
        for key in expired:
            self._drop(key)
        return len(expired)

    def _drop(self, key: str) -> None:
        """Forget a session (under ``self._lock``); close its environment now, or when its call ends."""
        session = self._sessions.pop(key, None)
        if session is not None:
            session.ended = True
            self._close_if_free(session)

    @staticmethod
    def _close_if_free(session: Session) -> None:
        """Close an ended session's environment unless a call holds it (under ``self._lock``)."""
        if not session.closed and session.lock.acquire(blocking=False):
            try:
                session.env.close()
            finally:
                session.closed = True
                session.lock.release()

    @contextmanager
    def use(self, key: str) -> Iterator[Environment]:
        session = self._sessions.get(key)
        if session is None:
            raise self._unknown(key)
        try:
            with session.lock:
                if session.ended:  # ended while this call waited for it
                    raise self._unknown(key)
                session.last_used = time.monotonic()
                try:
                    yield session.env
                finally:
                    session.last_used = time.monotonic()
                    if session.renewed is not None:  # a call renews the lease too
                        session.renewed = session.last_used
        finally:
            if session.ended:  # dropped during a call: the last call out closes it
                with self._lock:
                    self._close_if_free(session)

    @staticmethod
    def _unknown(key: str) -> UsageError:
        error = UsageError(f"unknown session {key[:12]!r}: it ended, was dropped as idle, "
                           "or the server restarted; start a new one")
        error.http_status = 404  # type: ignore[attr-defined]
        return error

    def close(self, key: str) -> None:
        with self._lock:
            self._drop(key)

    def close_all(self) -> None:
        with self._lock:
            for key in list(self._sessions):
                self._drop(key)
