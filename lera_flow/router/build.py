"""The one router factory: a ready ``Router`` (with its response cache) from settings.

One place decides how ``cache_mode``/``cache_dir`` become a ``ResponseCache``
(none for ``off``), so the CLI, the Python API, the service (and its worker
processes) and a run's workers construct routers the same way; limits and a
budget ledger shared across processes are passed in, never built here.
"""

from __future__ import annotations

import argparse
from typing import Any

from lera_flow.cache.response_store import ResponseCache
from lera_flow.router.accounting import Accounting
from lera_flow.router.provider_limits import ConcurrencyLimits
from lera_flow.router.router import Router
from lera_flow.router.settings import RouterSettings


def build_router(
    settings: RouterSettings | argparse.Namespace | None = None,
    *,
    limiter: ConcurrencyLimits | None = None,
    accounting: Accounting | None = None,
    **overrides: Any,
) -> Router:
    """A router for ``settings`` (a ``RouterSettings`` or the parsed CLI arguments; fields given
    as ``overrides`` win), with the calls-in-flight ``limiter`` and budget ``accounting`` a run
    or server shares (default: the router's own)."""
    if isinstance(settings, argparse.Namespace):
        settings = RouterSettings.from_args(settings, **overrides)
    elif settings is None:
        settings = RouterSettings(**overrides)
    elif overrides:
        settings = RouterSettings(**{**dict(settings), **overrides})
    cache = None if settings.cache_mode == "off" else ResponseCache(settings.cache_dir, settings.cache_mode)
    return Router(settings, cache, limiter=limiter, accounting=accounting)
