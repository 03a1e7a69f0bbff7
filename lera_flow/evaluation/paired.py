"""A paired test of two runs' success on the same episodes: the exact McNemar test.

``paired_sr(a, b)`` takes each run's finished episodes of one Table-I row,
keyed by (task, run), and returns the discordant counts and the two-sided
exact p-value, or None when the runs do not share the same episodes.
"""

from __future__ import annotations

from math import comb
from typing import Mapping

from pydantic import BaseModel, ConfigDict


class PairedTest(BaseModel):
    """SR of run B against run A on the same episodes."""

    model_config = ConfigDict(frozen=True)

    episodes: int
    only_a: int
    """Episodes A solved and B did not."""
    only_b: int
    """Episodes B solved and A did not."""
    p_value: float
    """Two-sided exact McNemar (binomial on the discordant pairs); 1.0 with none."""


def mcnemar_exact(only_a: int, only_b: int) -> float:
    """Two-sided exact McNemar p-value for the discordant counts."""
    n = only_a + only_b
    if n == 0:
        return 1.0
    tail = sum(comb(n, i) for i in range(min(only_a, only_b) + 1)) / 2 ** n
    return min(1.0, 2.0 * tail)


def paired_sr(a: Mapping[tuple[int, int], bool], b: Mapping[tuple[int, int], bool]) -> PairedTest | None:
    """The paired test of success on episodes keyed (task, run); None unless both runs hold
    exactly the same episodes."""
    if not a or set(a) != set(b):
        return None
    only_a = sum(1 for k in a if a[k] and not b[k])
    only_b = sum(1 for k in a if b[k] and not a[k])
    return PairedTest(episodes=len(a), only_a=only_a, only_b=only_b, p_value=mcnemar_exact(only_a, only_b))
