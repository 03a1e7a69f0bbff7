"""Remove secrets from any text before lera-flow stores or prints it.

``redact(text, secrets)`` replaces the given secrets (the configured key), the
value of every environment variable that names a key, token or secret (the
provider variables litellm reads among them) and anything shaped
like a credential (``Bearer ...``, ``sk-...``, ``key=...``, URL user info).
Provider errors pass through it when they are made, and the CLI once more
before it prints. ``mask_secrets`` masks only the known values (no patterns): the
router applies it to what a model says, so an echoed key is never stored or served
while ordinary words such as ``key: ...`` in a plan stay as they are.
"""

from __future__ import annotations

import os
import re
from typing import Iterable

MASK = "***"
_SECRET_VARIABLE = re.compile(r"(KEY|TOKEN|SECRET|PASSWORD|PASSWD|CREDENTIALS?)$|^AZURE_AD_", re.I)
_MIN_SECRET_LENGTH = 6
"""Shorter values (``1``, ``true``) would mask ordinary words."""
_PATTERNS: tuple[tuple[re.Pattern[str], str], ...] = (
    (re.compile(r"(?i)(bearer\s+)[^\s'\",;]+"), rf"\1{MASK}"),
    (re.compile(r"(?i)\b(sk|pk|rk)-[A-Za-z0-9_\-\*\.]{6,}"), rf"\1-{MASK}"),
    (re.compile(r"\bAIza[0-9A-Za-z_\-]{20,}"), MASK),
    (re.compile(r"(?i)\b((?:api[_-]?)?key|token|secret|password|access_token)(\s*[=:]\s*['\"]?)(?![\w-]*\s*[=:])[^\s'\"&,;}]+"),
     rf"\1\2{MASK}"),
    (re.compile(r"(?i)(x-api-key\s*[:=]\s*)[^\s'\",;]+"), rf"\1{MASK}"),
    (re.compile(r"(\w+://)[^/\s@]+@"), r"\1"),
)

def environment_secrets(environ: dict[str, str] | None = None) -> list[str]:
    """Values of environment variables whose names say they hold a secret."""
    env = os.environ if environ is None else environ
    return [
        value for name, value in env.items()
        if _SECRET_VARIABLE.search(name) and len(value) >= _MIN_SECRET_LENGTH
    ]


def redact(text: str, secrets: Iterable[str | None] = ()) -> str:
    """``text`` with every known secret and credential-shaped token masked."""
    if not text:
        return text
    values = {s for s in secrets if s and len(s) >= _MIN_SECRET_LENGTH} | set(environment_secrets())
    for value in sorted(values, key=len, reverse=True):  # longest first: no partial leftovers
        text = text.replace(value, MASK)
    for pattern, replacement in _PATTERNS:
        text = pattern.sub(replacement, text)
    return text


def mask_secrets(text: str, secrets: Iterable[str | None] = ()) -> str:
    """``text`` with the given secrets and the secret environment variables' values masked."""
    if not text:
        return text
    values = {s for s in secrets if s and len(s) >= _MIN_SECRET_LENGTH} | set(environment_secrets())
    for value in sorted(values, key=len, reverse=True):
        if value in text:
            text = text.replace(value, MASK)
    return text
