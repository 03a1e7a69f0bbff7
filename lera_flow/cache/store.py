"""The response store: recorded model answers on disk, keyed by request hash.

``ResponseCache`` wraps a ``diskcache.Cache`` (SQLite plus files, safe for
concurrent processes) and stores each answer as a JSON ``CachedResponse``, so
nothing is pickled and old entries stay readable. It knows nothing about
providers; the router decides when to read and write (see ``modes``).
"""

from __future__ import annotations

import os
import threading
from datetime import datetime, timezone
from pathlib import Path
from typing import Any, Iterator

from pydantic import BaseModel, ConfigDict, ValidationError

from lera_flow.cache.modes import CACHE_MODES, CacheMode
from lera_flow.errors import CacheError, UsageError

VALUE_VERSION = 1
DEFAULT_DIRECTORY = ".lera_cache"


class CachedResponse(BaseModel):
    """One recorded answer. Plain JSON with a version field; never holds images or keys."""

    model_config = ConfigDict(frozen=True, extra="ignore")

    version: int = VALUE_VERSION
    text: str
    provider: str
    model: str
    model_id: str = ""
    stage: str = ""
    prompt_tokens: int | None = None
    completion_tokens: int | None = None
    cost_usd: float | None = None
    latency_s: float = 0.0
    created_at: str = ""

    @staticmethod
    def now() -> str:
        return datetime.now(timezone.utc).isoformat(timespec="seconds")


class CacheStats(BaseModel):
    model_config = ConfigDict(frozen=True)

    directory: str
    entries: int
    size_bytes: int
    hits: int
    misses: int


class ResponseCache:
    """Recorded answers under ``directory``; opened lazily, never for mode ``off``."""

    def __init__(self, directory: str | os.PathLike[str] = DEFAULT_DIRECTORY, mode: CacheMode = "record") -> None:
        if mode not in CACHE_MODES:
            raise UsageError(f"unknown cache mode {mode!r}; expected one of {', '.join(CACHE_MODES)}")
        self.directory = Path(directory)
        self.mode: CacheMode = mode
        self._store: Any = None
        self._lock = threading.Lock()

    def _open(self) -> Any:
        if self._store is None:
            with self._lock:
                if self._store is None:
                    import diskcache

                    try:
                        store = diskcache.Cache(
                            str(self.directory), eviction_policy="none", size_limit=2**40
                        )
                        store.stats(enable=True)
                    except (OSError, diskcache.Timeout) as exc:
                        raise CacheError(f"cannot open the response cache at {self.directory}: {exc}") from exc
                    self._store = store
        return self._store

    def get(self, key: str) -> CachedResponse | None:
        """The recorded answer for ``key``, or None (counted as a hit or a miss)."""
        raw = self._open().get(key)
        if raw is None:
            return None
        try:
            return CachedResponse.model_validate_json(raw)
        except ValidationError as exc:
            raise CacheError(f"corrupt cache entry {key} in {self.directory}: {exc}") from exc

    def put(self, key: str, value: CachedResponse) -> None:
        self._open().set(key, value.model_dump_json())

    def __contains__(self, key: str) -> bool:
        return key in self._open()

    def items(self) -> Iterator[tuple[str, CachedResponse]]:
        """Every entry, sorted by key (stable files for cassettes)."""
        store = self._open()
        for key in sorted(k for k in store.iterkeys() if isinstance(k, str)):
            raw = store.get(key, retry=True)
            if raw is not None:
                yield key, CachedResponse.model_validate_json(raw)

    def stats(self) -> CacheStats:
        store = self._open()
        hits, misses = store.stats()
        return CacheStats(
            directory=str(self.directory),
            entries=len(store),
            size_bytes=int(store.volume()),
            hits=hits,
            misses=misses,
        )

    def clear(self) -> int:
        """Delete every entry and reset the counters; returns how many were deleted."""
        store = self._open()
        removed = int(store.clear(retry=True))
        store.stats(enable=True, reset=True)
        return removed

    def close(self) -> None:
        if self._store is not None:
            self._store.close()
            self._store = None

    def __enter__(self) -> "ResponseCache":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def __getstate__(self) -> dict[str, Any]:
        # Picklable for process pools: each process reopens the directory.
        return {"directory": self.directory, "mode": self.mode}

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__init__(state["directory"], state["mode"])  # type: ignore[misc]
