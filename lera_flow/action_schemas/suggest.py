"""Did-you-mean suggestions for action names, made only when the words are genuinely close.

``close_match(word, choices)`` returns the choice within a small edit distance
(an adjacent transposition counts as one edit), scaled to the word's length:
one edit for words up to 6 characters, two up to 12, three beyond. ``pikc``
gets ``pick``; ``turnto`` gets nothing from ``turn_on`` (two edits), so it is
not told "did you mean 'switchon'?". Object names keep difflib's similarity
(``lera_flow.action_schemas.vocabulary``): there a shared word is a real hint.
"""

from __future__ import annotations

from typing import Iterable


def allowed_edits(word: str) -> int:
    return 1 if len(word) <= 6 else 2 if len(word) <= 12 else 3


def edit_distance(a: str, b: str, limit: int) -> int:
    """Optimal-string-alignment distance between ``a`` and ``b``, or ``limit + 1`` if larger."""
    if abs(len(a) - len(b)) > limit:
        return limit + 1
    previous2: list[int] = []
    previous = list(range(len(b) + 1))
    for i in range(1, len(a) + 1):
        current = [i] + [0] * len(b)
        for j in range(1, len(b) + 1):
            cost = 0 if a[i - 1] == b[j - 1] else 1
            current[j] = min(previous[j] + 1, current[j - 1] + 1, previous[j - 1] + cost)
            if i > 1 and j > 1 and a[i - 1] == b[j - 2] and a[i - 2] == b[j - 1]:
                current[j] = min(current[j], previous2[j - 2] + 1)
        if min(current) > limit:
            return limit + 1
        previous2, previous = previous, current
    return previous[-1]


def close_match(word: str, choices: Iterable[str]) -> str | None:
    """The closest choice (case-insensitive) within the allowed edits, or None."""
    folded = word.casefold()
    limit = allowed_edits(folded)
    best: tuple[int, str] | None = None
    for choice in choices:
        distance = edit_distance(folded, choice.casefold(), limit)
        if distance <= limit and (best is None or distance < best[0]):
            best = (distance, choice)
    return best[1] if best is not None else None
