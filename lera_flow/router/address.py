"""Where a model call goes: the part of a call's identity that selects the server.

``call_address`` is the one place that computes it, for the cache key and for
cassettes: the API base (``--api-base``, else the provider's base variable,
else ``default``: the provider's own endpoint), normalised per family as the
call itself is, and for Azure the deployment and the API version
(``--api-version``, else its variables). User info, query and fragment never
enter it (they may hold credentials); a trailing slash and the host's case do
not matter.
"""

from __future__ import annotations

import os
from typing import Mapping
from urllib.parse import urlsplit, urlunsplit

from lera_flow.router.families import base_variables, normalise_api_base
from lera_flow.router.model_ref import model_ref
from lera_flow.router.settings import RouterSettings

def normalized_base(url: str) -> str:
    """``url`` as it identifies a server: scheme and host lower case, port kept, path without
    a trailing slash; no user info, query or fragment."""
    parts = urlsplit(url.strip())
    host = (parts.hostname or "").lower()
    if parts.port:
        host = f"{host}:{parts.port}"
    return urlunsplit((parts.scheme.lower(), host, parts.path.rstrip("/"), "", ""))


def call_address(
    provider: str, model: str, settings: RouterSettings, environ: Mapping[str, str] | None = None
) -> dict[str, str]:
    """The address of a call to ``model`` through ``provider`` under ``settings``."""
    env = os.environ if environ is None else environ
    base = settings.api_base or next((env[v] for v in base_variables(provider) if env.get(v)), None)
    base = normalise_api_base(provider, base)  # '--api-base http://h' and 'http://h/v1' are one server
    address = {"api_base": normalized_base(base) if base else "default"}
    if provider == "azure":
        address["deployment"] = model_ref(model).name
        address["api_version"] = (settings.api_version or env.get("AZURE_API_VERSION", "")
                                  or env.get("OPENAI_API_VERSION", ""))
    return address
