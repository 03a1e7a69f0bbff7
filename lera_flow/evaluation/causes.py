"""Why a run's episodes failed, each distinct cause once with a count, for the terminal.

Groups the failed replans of failed episodes by (error class, stage, model,
message), so ``2 × AuthenticationError: ... (stage explain, openai/gpt-4o-mini)``
tells a user what to fix instead of only that something failed. Replans that got
no answer are counted per kind (``no_answers``) and said in words
(``3 replans refused by the model``).
"""

from __future__ import annotations

from collections import Counter
from typing import Iterable

from lera_flow.agent.records import EpisodeRecord


def plural(count: int, word: str) -> str:
    """``1 episode``, ``2 episodes``."""
    return f"{count} {word}" if count == 1 else f"{count} {word}s"


def failure_causes(records: Iterable[EpisodeRecord], categories: frozenset[str]) -> list[tuple[int, str]]:
    """(episodes, cause) for the failed episodes whose failure is in ``categories``, most common first."""
    counts: Counter[str] = Counter()
    for record in records:
        if record.failure not in categories:
            continue
        failed = next((r.result.failure for r in reversed(record.replans) if r.result.failure), None)
        if failed is None:
            counts[f"{record.failure}: {record.failure_message or 'no message'}"] += 1
            continue
        where = ", ".join(part for part in (f"stage {failed.stage}" if failed.stage else "", failed.model) if part)
        counts[f"{failed.error or failed.kind}: {failed.message}" + (f" ({where})" if where else "")] += 1
    return sorted(((n, cause) for cause, n in counts.items()), key=lambda item: (-item[0], item[1]))


NO_ANSWER_KINDS = ("refusal", "blocked", "empty")
_NO_ANSWER_WORDS = {"refusal": "refused by the model", "blocked": "blocked by the provider",
                    "empty": "answered with nothing"}


def no_answers(records: Iterable[EpisodeRecord]) -> dict[str, int]:
    """Replans that got no answer, per kind (``refusal``, ``blocked``, ``empty``), only kinds seen."""
    counts: Counter[str] = Counter()
    for record in records:
        for replan in record.replans:
            failure = replan.result.failure
            if failure is not None and failure.kind in NO_ANSWER_KINDS:
                counts[failure.kind] += 1
    return {kind: counts[kind] for kind in NO_ANSWER_KINDS if counts[kind]}


def no_answer_sentence(counts: dict[str, int]) -> str:
    """``3 replans refused by the model, 1 blocked by the provider`` (empty: none)."""
    return ", ".join(f"{plural(n, 'replan')} {_NO_ANSWER_WORDS[kind]}" for kind, n in counts.items() if n)
