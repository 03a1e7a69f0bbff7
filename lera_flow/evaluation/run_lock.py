"""Only one process may write a run directory: an advisory lock on ``<run>/.lock``.

Two ``--resume`` runs of the same directory would both run every episode (and
pay twice with a real model); the second one is refused, naming the PID of
the first. The lock is ``flock``-based, so a killed run (even SIGKILL) leaves
no stale lock behind: the kernel releases it with the process.
"""

from __future__ import annotations

import fcntl
import os
from pathlib import Path
from types import TracebackType

from lera_flow.atomic_files import storage_error
from lera_flow.errors import UsageError

LOCK_FILE = ".lock"


class RunLock:
    """``with RunLock(run_dir):`` holds the directory for this process."""

    def __init__(self, run_dir: str | os.PathLike[str]) -> None:
        self.path = Path(run_dir) / LOCK_FILE
        self._fd: int | None = None

    def __enter__(self) -> "RunLock":
        try:
            fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o644)
        except OSError as exc:
            raise storage_error(exc, self.path) from None
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            holder = os.read(fd, 64).decode("ascii", "replace").strip() or "unknown"
            os.close(fd)
            raise UsageError(
                f"{self.path.parent} is being written by another lera-flow run (PID {holder}); "
                "wait for it to finish, stop it, or use another --out"
            ) from None
        os.ftruncate(fd, 0)
        os.write(fd, f"{os.getpid()}\n".encode("ascii"))
        self._fd = fd
        return self

    def __exit__(self, kind: type[BaseException] | None, exc: BaseException | None,
                 tb: TracebackType | None) -> None:
        if self._fd is not None:
            os.ftruncate(self._fd, 0)
            fcntl.flock(self._fd, fcntl.LOCK_UN)
            os.close(self._fd)
            self._fd = None
