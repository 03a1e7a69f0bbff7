"""``printable``: model text shown on a terminal cannot drive it."""

from __future__ import annotations

import unicodedata

from hypothesis import given, strategies as st

from lera_flow.terminal import printable


def test_escapes_are_visible_and_ordinary_text_is_kept() -> None:
    assert printable("a\x1b[31mb\x07\x9b\u202ec\u2066d\u200b\r\n\tend") == (
        "a\\x1b[31mb\\x07\\x9b\\u202ec\\u2066d\\u200b\\x0d\n\tend")
    assert printable("café 日本 ñ — “quoted” 🙂") == "café 日本 ñ — “quoted” 🙂"
    assert printable("tag\U000e0041") == "tag\\U000e0041"


@given(st.text())
def test_nothing_that_steers_a_terminal_survives(text: str) -> None:
    shown = printable(text)
    assert all(ch in "\n\t" or unicodedata.category(ch) not in ("Cc", "Cf", "Cs", "Zl", "Zp") for ch in shown)
    assert shown.count("\n") == text.count("\n")
