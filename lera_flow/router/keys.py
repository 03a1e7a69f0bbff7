"""Which API key a call may carry: a provider's own key only ever goes to its own host.

``api_key_for(provider, settings)`` returns the key to hand litellm, or None to
let litellm read the provider's variable (only when the call goes to that
provider's own host). For any other ``--api-base`` the key comes from the
variable the user named (``--api-key-env``) or a placeholder is sent.
"""

from __future__ import annotations

import os
from urllib.parse import urlsplit

from lera_flow.errors import AuthenticationError
from lera_flow.router.families import family_of
from lera_flow.router.settings import RouterSettings

PLACEHOLDER_KEY = "no-key"
"""Sent to a server that is not the provider's own, so litellm never falls back to the
provider's variable (local OpenAI-compatible servers rarely check a key)."""


def own_host(provider: str, api_base: str | None) -> bool:
    """Whether a call to ``api_base`` (None: the provider's default) stays with ``provider``."""
    family = family_of(provider)
    if api_base is None or family is None:
        return True
    if family.owns(api_base):
        return True
    configured = os.environ.get(family.base_env) if family.base_env else None
    return bool(configured) and _same_host(configured, api_base)  # e.g. the AZURE_API_BASE resource


def _same_host(a: str, b: str) -> bool:
    pa, pb = urlsplit(a), urlsplit(b)
    return (pa.hostname, pa.port) == (pb.hostname, pb.port)


def api_key_for(provider: str, settings: RouterSettings, model: str = "") -> str | None:
    """The key to send, or None: litellm reads the provider's own variable (own host only)."""
    if settings.api_key is not None:
        return settings.api_key.get_secret_value()
    if settings.api_key_env:
        value = os.environ.get(settings.api_key_env)
        if not value:
            error = AuthenticationError(
                f"--api-key-env {settings.api_key_env}: that variable is not set or empty",
                provider=provider, model=model or provider, retryable=False,
            )
            error.exit_code = 2
            raise error
        return value
    family = family_of(provider)
    if family is None or family.key_env is None:
        return None  # no provider key to protect (local servers read their own variables)
    if own_host(provider, settings.api_base):
        return None
    return PLACEHOLDER_KEY
