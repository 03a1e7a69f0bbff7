"""The response store: recorded model answers on disk, keyed by request hash.

``ResponseCache`` wraps a ``diskcache.Cache`` (SQLite plus files, safe for
concurrent processes) and stores each answer as a JSON ``CachedResponse``, so
nothing is pickled and old entries stay readable. Each value carries the
call's full ``CallIdentity``. ``single_flight(key)`` makes concurrent callers
of one key (threads, processes, Ray actors) wait for one provider call
(``inflight``). It knows nothing about providers; the router decides when to
read and write (see ``modes``).
"""

from __future__ import annotations

import os
import sqlite3
import threading
from datetime import datetime, timezone
from pathlib import Path
from contextlib import contextmanager
from typing import Any, Iterator, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError

from lera_flow.cache.inflight import LOCK_PREFIX, KeyLocks, store_lock
from lera_flow.cache.keys import CallIdentity, SampleIdentity
from lera_flow.cache.modes import CACHE_MODES, CacheMode
from lera_flow.defaults import CACHE_DIR, CACHE_MODE
from lera_flow.errors import CacheError, UsageError

VALUE_VERSION = 2
DEFAULT_DIRECTORY = CACHE_DIR
Outcome = Literal["answer", "refusal", "blocked", "empty"]


class CachedResponse(BaseModel):
    """One recorded answer. Plain JSON with a version field; never holds images or keys.

    Only answers of the model are stored (a refusal or a safety block is one);
    a provider failure (429, 5xx, timeout, auth) never is."""

    model_config = ConfigDict(frozen=True, extra="ignore", allow_inf_nan=False)

    version: int = VALUE_VERSION
    text: str
    provider: str
    model: str
    model_id: str = ""
    stage: str = ""
    prompt_tokens: int | None = Field(None, ge=0)
    completion_tokens: int | None = Field(None, ge=0)
    cost_usd: float | None = Field(None, ge=0.0)
    latency_s: float = Field(0.0, ge=0.0)
    created_at: str = ""
    outcome: Outcome = "answer"
    outcome_detail: str = ""
    notes: tuple[str, ...] = ()
    """What the router changed in the provider's answer (e.g. a negative token count dropped)."""
    identity: CallIdentity | None = None
    """Everything the key was computed from (None only in entries written before version 2)."""
    recorded_for: SampleIdentity | None = None
    """The call that recorded this answer (in the shared scope, other episodes may reuse it)."""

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
    """Recorded answers under ``directory``; opened lazily, never for mode ``off``.

    Only ``record`` (the one mode that writes) creates the directory; reading a
    cache that does not exist finds nothing, and leaves nothing behind."""

    def __init__(self, directory: str | os.PathLike[str] = DEFAULT_DIRECTORY,
                 mode: CacheMode = CACHE_MODE) -> None:
        if mode not in CACHE_MODES:
            raise UsageError(f"unknown cache mode {mode!r}; expected one of {', '.join(CACHE_MODES)}")
        self.directory = Path(directory)
        self.mode: CacheMode = mode
        self._store: Any = None
        self._lock = threading.Lock()
        self._key_locks = KeyLocks()

    @property
    def exists(self) -> bool:
        """A cache has been recorded here (the folder holds a ``cache.db``)."""
        return bool(self._guarded(lambda: (self.directory / "cache.db").is_file()))

    def _open(self) -> Any:
        if self._store is None:
            with self._lock:
                if self._store is None:
                    import diskcache

                    if self.directory.exists() and not self.directory.is_dir():
                        raise CacheError(f"the response cache {self.directory} is a file, not a folder; "
                                         "point --cache-dir at a folder")
                    try:
                        store = diskcache.Cache(
                            str(self.directory), eviction_policy="none", size_limit=2**40
                        )
                        store.stats(enable=True)
                    except sqlite3.DatabaseError as exc:
                        raise self._broken(exc) from None
                    except (OSError, diskcache.Timeout) as exc:
                        raise CacheError(f"cannot open the response cache at {self.directory}: "
                                         f"{getattr(exc, 'strerror', None) or exc}") from None
                    self._store = store
        return self._store

    def _broken(self, exc: Exception) -> CacheError:
        """The error for an unreadable ``cache.db``: what happened and how to rebuild."""
        if "full" in str(exc).lower():
            return CacheError(f"the response cache at {self.directory} cannot be written: {exc}; "
                              "free some space, or use another --cache-dir")
        return CacheError(
            f"the response cache at {self.directory} is damaged ({exc}); rebuild it with "
            f"`rm -r {self.directory}` (the next record run starts a new one; `lera-flow cache import` "
            "restores answers from a cassette), or use another --cache-dir"
        )

    def _guarded(self, action: Any) -> Any:
        try:
            return action()
        except sqlite3.DatabaseError as exc:
            raise self._broken(exc) from None
        except OSError as exc:
            from lera_flow.atomic_files import storage_error

            raise storage_error(exc, self.directory, doing="use the response cache in") from None

    def get(self, key: str) -> CachedResponse | None:
        """The recorded answer for ``key``, or None (counted as a hit or a miss)."""
        if self._store is None and self.mode != "record" and not self.exists:
            return None  # nothing recorded here, and a read must not create the folder
        raw = self._guarded(lambda: self._open().get(key))
        if raw is None:
            return None
        try:
            return CachedResponse.model_validate_json(raw)
        except ValidationError as exc:
            raise CacheError(f"corrupt cache entry {key} in {self.directory}: {exc}") from exc

    def put(self, key: str, value: CachedResponse) -> None:
        self._guarded(lambda: self._open().set(key, value.model_dump_json()))

    @contextmanager
    def single_flight(self, key: str, expire_s: float) -> Iterator[None]:
        """Hold ``key`` against every other caller of this folder (threads, processes, Ray
        actors) while one provider call is made; a holder gone for ``expire_s`` loses it."""
        with self._key_locks.hold(key):
            store = self._open()
            with store_lock(store, key, expire_s):
                yield

    def __contains__(self, key: str) -> bool:
        if self._store is None and not self.exists:
            return False
        return bool(self._guarded(lambda: key in self._open()))

    def items(self) -> Iterator[tuple[str, CachedResponse]]:
        """Every entry, sorted by key (stable files for cassettes)."""
        if self._store is None and not self.exists:
            return
        store = self._open()
        keys = self._guarded(lambda: list(store.iterkeys()))
        for key in sorted(k for k in keys if isinstance(k, str) and not k.startswith(LOCK_PREFIX)):
            raw = store.get(key, retry=True)
            if raw is not None:
                yield key, CachedResponse.model_validate_json(raw)

    def stats(self) -> CacheStats:
        if self._store is None and not self.exists:
            return CacheStats(directory=str(self.directory), entries=0, size_bytes=0, hits=0, misses=0)
        store = self._open()
        hits, misses = self._guarded(store.stats)
        return CacheStats(
            directory=str(self.directory),
            entries=len(store),
            size_bytes=int(store.volume()),
            hits=hits,
            misses=misses,
        )

    def clear(self) -> int:
        """Delete every entry and reset the counters; returns how many were deleted."""
        if self._store is None and not self.exists:
            return 0
        store = self._open()
        removed = int(self._guarded(lambda: store.clear(retry=True)))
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
