"""Bearer-token access to lera-flow's HTTP servers (``serve`` and ``serve-env``).

The token comes from ``--token-file`` or ``$LERA_FLOW_TOKEN``; a server refuses
to listen beyond the loopback interface without one. ``BearerCheck`` compares
the ``Authorization`` header in constant time. The token is never logged:
every trace and error body goes through ``redact`` with it.
"""

from __future__ import annotations

import hmac
import ipaddress
import os
from pathlib import Path
from typing import Mapping

from lera_flow.errors import ServiceAuthError, UsageError

TOKEN_VARIABLE = "LERA_FLOW_TOKEN"
MIN_TOKEN_CHARS = 16
MAKE_A_TOKEN = "python3 -c \"import secrets; print(secrets.token_urlsafe(32))\""


def load_token(token_file: str | None, environ: Mapping[str, str] | None = None) -> str | None:
    """The token from ``token_file`` (stripped) or else ``$LERA_FLOW_TOKEN``; None if neither."""
    env = os.environ if environ is None else environ
    if token_file:
        path = Path(token_file)
        try:
            token = path.read_text(encoding="utf-8").strip()
        except (OSError, UnicodeDecodeError) as exc:
            reason = getattr(exc, "strerror", None) or str(exc)
            raise UsageError(f"cannot read the token file {path} ({reason}); check --token-file") from None
        where = f"--token-file {path}"
    else:
        token = env.get(TOKEN_VARIABLE, "").strip()
        if not token:
            return None
        where = f"${TOKEN_VARIABLE}"
    if len(token) < MIN_TOKEN_CHARS or any(c.isspace() or not c.isprintable() for c in token):
        raise UsageError(  # NUL and other control characters too: --token-file /proc/self/environ is no token
            f"{where}: a token needs at least {MIN_TOKEN_CHARS} characters and no spaces or control characters; "
            f"make one with {MAKE_A_TOKEN}"
        )
    return token


def is_loopback(host: str) -> bool:
    """True for ``localhost``, ``127.x.x.x`` and ``::1``: only this machine can connect."""
    if host.lower() == "localhost":
        return True
    try:
        return ipaddress.ip_address(host.strip("[]")).is_loopback
    except ValueError:
        return False


def check_exposure(host: str, token: str | None, command: str) -> None:
    """Refuse to listen on a non-loopback address without a token."""
    if token is None and not is_loopback(host):
        raise UsageError(
            f"lera-flow {command} --host {host} listens beyond this machine: give a token "
            f"(${TOKEN_VARIABLE} or --token-file FILE; make one with {MAKE_A_TOKEN}), "
            "or use --host 127.0.0.1"
        )


class BearerCheck:
    """Accepts ``Authorization: Bearer <token>`` when it matches (or anything when no token is set)."""

    def __init__(self, token: str | None) -> None:
        self._token = token.encode("utf-8") if token else None

    @property
    def enabled(self) -> bool:
        return self._token is not None

    def check(self, authorization: str | None) -> None:
        if self._token is None:
            return
        scheme, _, given = (authorization or "").partition(" ")
        if scheme.lower() != "bearer" or not given:
            raise ServiceAuthError("this service needs 'Authorization: Bearer <token>'")
        if not hmac.compare_digest(given.strip().encode("utf-8"), self._token):
            raise ServiceAuthError("the bearer token is wrong")
