"""Sizes as people read them."""

from __future__ import annotations

import pytest

from lera_flow.units import human_bytes


@pytest.mark.parametrize(("count", "text"), [(0, "0 bytes"), (999, "999 bytes"), (1000, "1.0 kB"),
                                             (1536, "1.5 kB"), (2_097_152, "2.1 MB"), (3 * 10**9, "3.0 GB")])
def test_human_bytes(count: int, text: str) -> None:
    assert human_bytes(count) == text
