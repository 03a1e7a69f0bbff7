"""A stochastic replanner for the loopback fake server: right with probability p, else wrong.

On tabletop task 1 after a forced drop (the cyan block slipped on the way to
the red bowl), it answers every Replan prompt with the right recovery plan with
probability ``p_right`` and otherwise with one of four different wrong plans,
each equally likely, from one seeded stream. Used by the voting tests and
``benchmarks/voting.py``.
"""

from __future__ import annotations

import random
import threading

from tests.fakeserver import FakeReply

RIGHT = "[locate('cyan block'), pick('cyan block'), locate('red bowl'), place('red bowl'), done()]"
WRONG = (
    "[place('red bowl'), done()]",  # as if the block were still held
    "[pick('cyan block'), locate('red bowl'), place('red bowl'), done()]",  # picks at the stale pose
    "[locate('cyan block'), pick('cyan block'), locate('gray block'), place('gray block'), done()]",
    "[locate('pink block'), pick('pink block'), locate('red bowl'), place('red bowl'), done()]",
)


class StochasticReplanner:
    """A ``FakeOpenAIServer`` responder; ``answers`` counts what it said."""

    def __init__(self, seed: int = 0, p_right: float = 0.5, delay_s: float = 0.0) -> None:
        self._rng = random.Random(seed)
        self._lock = threading.Lock()
        self.p_right = p_right
        self.delay_s = delay_s
        self.answers: dict[str, int] = {}
        self.sequence: list[str] = []
        """Every plan it answered, in the order the requests came."""

    def __call__(self, request) -> FakeReply:  # type: ignore[no-untyped-def]
        with self._lock:
            plan = RIGHT if self._rng.random() < self.p_right else self._rng.choice(WRONG)
            self.answers[plan] = self.answers.get(plan, 0) + 1
            self.sequence.append(plan)
        return FakeReply.of(f"New plan:\n{plan}", delay_s=self.delay_s)


def plurality_winner(plans: list[str]) -> str:
    """The most frequent plan, ties to the first drawn (what ``vote: majority`` should pick)."""
    best = max(plans.count(p) for p in plans)
    return next(p for p in plans if plans.count(p) == best)


def plurality_win_probability(samples: int = 5, p_right: float = 0.5, wrong: int = len(WRONG)) -> float:
    """Exact chance that the right plan wins a majority vote of ``samples`` draws (ties go
    to the first drawn, so a tie is won with the tied plans' share of first places)."""
    from itertools import product

    p = [p_right] + [(1 - p_right) / wrong] * wrong
    total = 0.0
    for draws in product(range(wrong + 1), repeat=samples):
        prob = 1.0
        for d in draws:
            prob *= p[d]
        counts = [draws.count(k) for k in range(wrong + 1)]
        best = max(counts)
        first_best = next(d for d in draws if counts[d] == best)
        total += prob * (first_best == 0)
    return total
