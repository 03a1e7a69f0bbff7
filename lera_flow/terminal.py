"""Text from outside (model output, task files) made safe to print on a terminal.

``printable`` keeps line breaks and tabs and writes every other control
character (ANSI/OSC escape sequences start with one), every format character
(the bidi overrides and isolates among them) and line/paragraph separators as
visible ``\\x1b`` / ``\\u202e`` escapes, so what a model wrote cannot recolour,
retitle or reorder the terminal. JSON output needs none of this: it escapes them.
"""

from __future__ import annotations

import re
import unicodedata

_UNSAFE_CATEGORIES = frozenset({"Cc", "Cf", "Cs", "Zl", "Zp"})
_NOT_PLAIN = re.compile(r"[^\n\t\x20-\x7e]")
"""Candidates: anything but printable ASCII, newline and tab (checked one by one)."""


def _escape(match: re.Match[str]) -> str:
    char = match.group()
    if unicodedata.category(char) not in _UNSAFE_CATEGORIES:
        return char
    code = ord(char)
    if code < 0x100:
        return f"\\x{code:02x}"
    return f"\\u{code:04x}" if code < 0x10000 else f"\\U{code:08x}"


def printable(text: str) -> str:
    """``text`` with control and format characters (except newline and tab) shown as escapes."""
    return _NOT_PLAIN.sub(_escape, text)
