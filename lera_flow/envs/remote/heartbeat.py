"""``Heartbeat``: a client keeps its remote session's lease alive from a thread of its own.

It renews the session every third of the server's ``session_lease_s``, whatever
the client is doing meanwhile (a model call of minutes holds no environment
call), so the server reclaims a session only when its client has died. It stops
when told to, or when the server no longer knows the session.
"""

from __future__ import annotations

import threading
from typing import Callable

RENEWALS_PER_LEASE = 3
"""Heartbeats per lease: the server reclaims a session after about this many missed in a row."""


class Heartbeat:
    """Calls ``renew()`` at once and then every ``lease_s / RENEWALS_PER_LEASE`` on a daemon
    thread until ``stop()``, or until ``renew`` returns False (the session is gone)."""

    def __init__(self, renew: Callable[[], bool], lease_s: float, *, name: str = "lera-flow-heartbeat") -> None:
        self.every_s = lease_s / RENEWALS_PER_LEASE
        self._renew = renew
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name=name, daemon=True)
        self._thread.start()

    def _run(self) -> None:
        while not self._stop.is_set() and self._renew():
            if self._stop.wait(self.every_s):
                return

    @property
    def alive(self) -> bool:
        return self._thread.is_alive()

    def stop(self) -> None:
        """Renew no more (a renewal on its way finishes on its own; nothing waits for it)."""
        self._stop.set()
