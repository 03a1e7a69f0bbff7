"""Cache modes and what each one lets the router do.

``live``: every call goes to the provider; answers are written (so a live run
can still be exported as a cassette) but never read. ``record``: read-through,
a miss calls the provider and stores the answer. ``replay``: answers come only
from the store; a miss raises ``CacheMiss`` and never calls a provider.
``off``: the store is neither read nor written (nothing is opened on disk).
"""

from __future__ import annotations

from typing import Literal, get_args

CacheMode = Literal["live", "record", "replay", "off"]
CACHE_MODES: tuple[str, ...] = get_args(CacheMode)


def reads(mode: CacheMode) -> bool:
    """Does this mode look answers up before calling a provider?"""
    return mode in ("record", "replay")


def writes(mode: CacheMode) -> bool:
    """Does this mode store fresh answers?"""
    return mode in ("live", "record")


def may_call(mode: CacheMode) -> bool:
    """May this mode call a provider at all?"""
    return mode != "replay"
