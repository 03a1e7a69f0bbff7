"""In-flight locks: one holder per key across store handles; a dead holder's lock is broken."""

from __future__ import annotations

import json
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

from lera_flow.cache.inflight import LOCK_PREFIX, store_lock
from lera_flow.cache.response_store import ResponseCache

KEY = "a" * 64


def test_a_second_holder_waits_for_the_first(tmp_path: Path) -> None:
    first, second = ResponseCache(tmp_path, "record"), ResponseCache(tmp_path, "record")
    order: list[str] = []
    with first.single_flight(KEY, expire_s=60):
        waiter = threading.Thread(target=lambda: (second.single_flight(KEY, 60).__enter__(), order.append("second")))
        waiter.start()
        time.sleep(0.3)
        order.append("first done")
    waiter.join(10)
    assert order == ["first done", "second"]


def test_a_lock_left_by_a_dead_process_is_broken(tmp_path: Path) -> None:
    dead = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True, text=True)
    pid = int(dead.stdout)
    cache = ResponseCache(tmp_path, "record")
    store = cache._open()
    store.set(LOCK_PREFIX + KEY, json.dumps([socket.gethostname(), pid, "x"]), expire=600)
    started = time.monotonic()
    with store_lock(store, KEY, expire_s=60):
        assert time.monotonic() - started < 5
    assert store.get(LOCK_PREFIX + KEY) is None


def test_locks_are_not_entries(tmp_path: Path) -> None:
    cache = ResponseCache(tmp_path, "record")
    with cache.single_flight(KEY, expire_s=60):
        assert list(cache.items()) == []
