"""Whether a stage's answer can be used: the provider's verdict, else what the text says.

A completion's ``outcome`` comes from the provider (``lera_flow.router.outcomes``).
An ``answer`` whose text is blank is ``empty``; one that is only a short apology
that declines the request ("I'm sorry, I can't assist with that.") is a
``refusal``. The text rule is deliberately narrow: a refusal is short, opens by
declining, and holds no action call, so a plan or an explanation that happens to
say "sorry" or "cannot" is still an answer.
"""

from __future__ import annotations

import re

from lera_flow.router.request import Completion, Outcome

MAX_REFUSAL_CHARS = 400
"""A longer text is an answer, whatever its first words (a refusal does not explain at length)."""

_CANNOT = r"(?:can ?not|can't|won't|will not|(?:am|'m) (?:unable|not able) to|must decline|have to decline)"
_DECLINED_TASK = (
    r"(?:help|assist|comply|provide|do (?:that|this)|fulfil|fulfill|process|complete|support|answer|respond|"
    r"continue|engage|view|see|identify|analy[sz]e|interpret|describe|generate|create|make|plan|perform)"
)
_OPENINGS = (
    r"(?:i'?m|i am) (?:really |very |so )?(?:sorry|afraid)\b[^.!?\n]{0,80}?\b" + _CANNOT,
    r"(?:sorry|apologies|my apologies|unfortunately)\b[^.!?\n]{0,80}?\b" + _CANNOT,
    r"i ?" + _CANNOT + r" (?:\w+ ){0,3}?" + _DECLINED_TASK,
    r"i (?:must|have to) (?:respectfully )?decline",
    r"as an ai\b[^.!?\n]{0,80}?\b" + _CANNOT,
)
_OPENING_RE = re.compile(r"^\W*(?:" + "|".join(_OPENINGS) + ")", re.IGNORECASE)
_CALL_RE = re.compile(r"[A-Za-z_]\w*\s*\(|\[[A-Z_]+\]")


def refuses(text: str) -> bool:
    """Whether ``text`` is a refusal in words: short, opening by declining, no action in it."""
    flat = " ".join(text.replace("\u2019", "'").replace("\u2018", "'").split())
    if not flat or len(flat) > MAX_REFUSAL_CHARS or _CALL_RE.search(flat):
        return False
    return _OPENING_RE.match(flat) is not None


def answer_outcome(completion: Completion) -> tuple[Outcome, str]:
    """(outcome, reason) of a completion: the provider's verdict, else the text's."""
    if completion.outcome != "answer":
        return completion.outcome, completion.outcome_detail
    if not completion.text.strip():
        return "empty", "the answer has no text"
    if refuses(completion.text):
        return "refusal", "the text declines: " + repr(" ".join(completion.text.split())[:120])
    return "answer", ""
