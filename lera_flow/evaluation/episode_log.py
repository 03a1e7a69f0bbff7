"""A run's ``episodes.jsonl``: durable, append-only episode records.

Only the parent process writes. Each record is one line, written, flushed and
fsynced before the next, so a killed run loses at most the episodes in flight.
A torn last line (the kill hit mid-write) is dropped on load and overwritten.
"""

from __future__ import annotations

import os
from pathlib import Path

from pydantic import ValidationError

from lera_flow.agent.records import NOT_TASK_RESULTS, EpisodeKey, EpisodeRecord
from lera_flow.atomic_files import storage_error
from lera_flow.errors import UserError

EPISODES_FILE = "episodes.jsonl"
RUN_AGAIN = NOT_TASK_RESULTS
"""Failures that say nothing about the agent (a provider error, a spent budget, the
environment gone): ``--resume`` runs those episodes again."""


class EpisodeStore:
    """Reads and appends ``<run_dir>/episodes.jsonl``."""

    def __init__(self, run_dir: str | os.PathLike[str]) -> None:
        self.path = Path(run_dir) / EPISODES_FILE
        self._fd: int | None = None

    def load(self, *, repair: bool = False) -> list[EpisodeRecord]:
        """Every complete record, first occurrence per key (a later record replaces
        one whose failure is in ``RUN_AGAIN``: ``--resume`` ran that episode again).

        Bytes after the last newline are a torn write (each record is written
        with its newline in one call); they are ignored, and with ``repair``
        cut off so that appends start on a clean line.
        """
        if not self.path.exists():
            return []
        try:
            data = self.path.read_bytes()
        except OSError as exc:
            raise storage_error(exc, self.path, doing="read") from None
        complete = data.rfind(b"\n") + 1
        records: list[EpisodeRecord] = []
        seen: dict[EpisodeKey, int] = {}
        for number, line in enumerate(data[:complete].split(b"\n")[:-1], start=1):
            if not line.strip():
                continue
            try:
                record = EpisodeRecord.model_validate_json(line)
            except ValidationError as exc:
                raise UserError(
                    f"{self.path}:{number}: not an episode record ({exc.error_count()} errors); "
                    "fix or delete that line, or start a new run directory"
                ) from None
            if record.key not in seen:
                seen[record.key] = len(records)
                records.append(record)
            elif records[seen[record.key]].failure in RUN_AGAIN:
                records[seen[record.key]] = record  # the episode was run again on --resume
        if repair and complete < len(data):
            try:
                with open(self.path, "r+b") as fh:
                    fh.truncate(complete)
                    fh.flush()
                    os.fsync(fh.fileno())
            except OSError as exc:
                raise storage_error(exc, self.path, doing="repair") from None
        return records

    def append(self, record: EpisodeRecord) -> None:
        """Write one record durably. If the disk refuses part of it, the partial line is
        cut back off, so the file holds whole lines and ``--resume`` redoes that episode."""
        line = record.model_dump_json().encode("utf-8") + b"\n"
        try:
            if self._fd is None:
                self.path.parent.mkdir(parents=True, exist_ok=True)
                self._fd = os.open(self.path, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o644)
            start = os.lseek(self._fd, 0, os.SEEK_END)
            try:
                view = memoryview(line)
                while view:
                    view = view[os.write(self._fd, view):]
                os.fsync(self._fd)
            except OSError:
                os.ftruncate(self._fd, start)
                raise
        except OSError as exc:
            self.close()
            raise storage_error(exc, self.path) from None

    def close(self) -> None:
        if self._fd is not None:
            os.close(self._fd)
            self._fd = None

    def __enter__(self) -> "EpisodeStore":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
