"""One provider call per identity in flight: a lock per cache key, across threads and processes.

Threads of one process queue on a ``threading.Lock`` per key; the one in front
takes the key's lock in the diskcache store (an ``add`` only one writer wins,
holding the owner's host and pid), which other processes and Ray actors on
the same cache folder wait for. A lock whose owner process is gone (killed
mid-call) is broken at once; any lock expires after ``expire_s``.
"""

from __future__ import annotations

import json
import os
import socket
import threading
import time
import uuid
from contextlib import contextmanager
from typing import Any, Iterator

LOCK_PREFIX = "inflight:"
"""Store keys of in-flight locks (never a 64-character answer key, never exported)."""
POLL_MAX_S = 0.05


class KeyLocks:
    """A ``threading.Lock`` per key, dropped when no thread holds or waits for it."""

    def __init__(self) -> None:
        self._guard = threading.Lock()
        self._locks: dict[str, tuple[threading.Lock, int]] = {}

    @contextmanager
    def hold(self, key: str) -> Iterator[None]:
        with self._guard:
            lock, users = self._locks.get(key, (threading.Lock(), 0))
            self._locks[key] = (lock, users + 1)
        try:
            with lock:
                yield
        finally:
            with self._guard:
                lock, users = self._locks[key]
                if users <= 1:
                    del self._locks[key]
                else:
                    self._locks[key] = (lock, users - 1)


def _owner_gone(raw: Any) -> bool:
    """The lock's owner was a process on this host that no longer exists."""
    try:
        host, pid, _ = json.loads(raw)
    except (TypeError, ValueError):
        return True  # not a lock we wrote: break it
    if host != socket.gethostname() or not isinstance(pid, int):
        return False
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return True
    except PermissionError:
        return False
    return False


@contextmanager
def store_lock(store: Any, key: str, expire_s: float) -> Iterator[None]:
    """Hold ``key``'s lock in the diskcache ``store`` (waiting for another holder)."""
    name = LOCK_PREFIX + key
    token = json.dumps([socket.gethostname(), os.getpid(), uuid.uuid4().hex])
    delay = 0.001
    while not store.add(name, token, expire=expire_s, retry=True):
        owner = store.get(name, retry=True)
        if owner is not None and _owner_gone(owner):
            with store.transact(retry=True):
                if store.get(name) == owner:
                    store.delete(name)
            continue
        time.sleep(delay)
        delay = min(delay * 2, POLL_MAX_S)
    try:
        yield
    finally:
        with store.transact(retry=True):
            if store.get(name) == token:
                store.delete(name)
