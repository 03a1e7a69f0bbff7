"""Providers by name: the built-in ones and third-party ones, found by entry point.

A provider registers under the ``lera_flow.providers`` entry-point group
(``name = "package.module:make"``, a callable taking the ``RouterSettings`` and
returning a ``Provider``); model strings ``name`` and ``name/...`` then go to
it from the CLI, a pipeline file and the service alike. The built-ins are
listed here too, so a checkout that was never installed still finds them.
"""

from __future__ import annotations

import importlib
from functools import lru_cache
from typing import Any, Callable

from lera_flow.entry_points import entry_point_targets
from lera_flow.errors import UsageError

ENTRY_POINT_GROUP = "lera_flow.providers"
BUILTIN_PROVIDERS: dict[str, str] = {
    "reference": "lera_flow.router.reference:make_reference",
}


@lru_cache(maxsize=1)
def provider_targets() -> dict[str, str]:
    """Provider name -> ``'module:attr'`` of its factory (entry points win over built-ins)."""
    return entry_point_targets(ENTRY_POINT_GROUP, BUILTIN_PROVIDERS)


def is_registered(name: str) -> bool:
    return name in provider_targets()


def provider_factory(name: str) -> Callable[[Any], Any] | None:
    """The factory registered as ``name``, or None (litellm serves that name)."""
    target = provider_targets().get(name)
    if target is None:
        return None
    module_name, _, attr = target.partition(":")
    try:
        return getattr(importlib.import_module(module_name), attr)  # type: ignore[no-any-return]
    except (ImportError, AttributeError) as exc:
        raise UsageError(f"provider {name!r} is registered as {target!r}, which cannot be loaded: {exc}") from None
