"""Nothing action-like is left out: the plan block must cover every action line of the answer.

``choose_block`` (``lera_flow.action_schemas.blocks``) picks one block among several;
``check_left_out`` then refuses the answer when another block holds an action
on a line of its own (a list entry, or a line that is little more than
actions), naming the first such line, so that a fragment is never returned as
the plan. Actions quoted in a sentence, and blocks headed as the old plan, may
be left out. ``check_conditionals`` refuses programs that branch
(``assert(...)``, ``if ...:``, ``else:``): no action schema has conditionals.
"""

from __future__ import annotations

import bisect
import re
from typing import Callable, Sequence

from lera_flow.action_schemas.blocks import Entry, line_marker
from lera_flow.action_schemas.scan import Item
from lera_flow.errors import PlanError

_CONDITIONAL_RE = re.compile(
    r"""^[ \t]*(?:\d{1,4}[ \t]*[.):][ \t]*|[-*+][ \t]+)?   # an optional list marker
        (?:assert\b(?:[ \t]*\(|[ \t]+\S)        # assert(...) / assert x
         | else[ \t]*:                          # else:
         | elif\b[^\n]*:                        # elif ...:
         | if\b[^\n]*:[ \t]*(?:$|[A-Za-z_]\w*[ \t]*\()  # if ...: at the end, or before a call
        )""",
    re.MULTILINE | re.VERBOSE,
)
"""Python-style branches, lower case as programs write them ("If the block falls, ..." is prose)."""
_QUOTED_PLAN_RE = re.compile(
    r"\b(?:old|previous|original|initial|current|earlier|existing|failed|given)\s+plan\b", re.IGNORECASE
)
_BLANK_LINE_RE = re.compile(r"\n[ \t]*\n")
_SENTENCE_RE = re.compile(r"[A-Za-z'\u2019]+(?:[ \t]+[A-Za-z'\u2019]+){2,}")
"""Three words in a row outside the actions: the line is a sentence, not an action line."""


def _shown(line: str) -> str:
    line = line.strip()
    return line if len(line) <= 80 else line[:80] + "…"


def check_conditionals(text: str) -> None:
    """Refuse an answer that branches: ``assert``, ``if ...:``, ``elif``, ``else:`` lines."""
    found = _CONDITIONAL_RE.search(text)
    if found is None:
        return
    number = text.count("\n", 0, found.start()) + 1
    end = text.find("\n", found.start())
    line = text[found.start() : end if end >= 0 else len(text)]
    raise PlanError(
        f"line {number} of the answer is a conditional ({_shown(line)!r}): a plan is a plain list of "
        "actions, without assert, if or else"
    )


def check_left_out(
    text: str, blocks: Sequence[Sequence[Entry]], chosen: Sequence[Entry], is_action: Callable[[Item], bool]
) -> None:
    """Raise ``PlanError`` when a block other than ``chosen`` holds an action line."""
    chosen_ids = {id(e) for e in chosen}
    starts = [0] + [i + 1 for i, ch in enumerate(text) if ch == "\n"]
    for block in blocks:
        items = [e for e in block if isinstance(e, Item)]
        if not items or any(id(e) in chosen_ids for e in items):
            continue
        quoted_until = _quote_end(text, items[0])
        lines = [_line_of(text, starts, item.start) for item in items]
        for item, (number, line) in zip(items, lines):
            if item.start < quoted_until or not is_action(item):
                continue
            on_line = [other for other, (n, _) in zip(items, lines) if n == number]
            if _action_line(line, on_line, starts[number - 1]):
                raise PlanError(
                    f"line {number} of the answer was not read: {_shown(line)!r} (the plan is read from one "
                    "list; write every action of the plan in it, and nothing else)"
                )


def _line_of(text: str, starts: list[int], pos: int) -> tuple[int, str]:
    index = bisect.bisect_right(starts, pos) - 1
    end = text.find("\n", starts[index])
    return index + 1, text[starts[index] : end if end >= 0 else len(text)]


def _action_line(line: str, items: list[Item], offset: int) -> bool:
    """A list entry, or a line whose text outside its actions is no sentence."""
    if line_marker(line):
        return True
    rest, cursor = [], 0
    for item in sorted(items, key=lambda i: i.start):
        rest.append(line[cursor : max(cursor, item.start - offset)])
        cursor = max(cursor, item.end - offset)
    rest.append(line[cursor:])
    return _SENTENCE_RE.search(" ".join(rest)) is None  # a heading of three words or more reads as a sentence


def _quote_end(text: str, first: Item) -> int:
    """Where the old plan quoted from ``first`` on ends (its first blank line), or 0 when the
    block is not headed as the old plan (on its first line, or the line before)."""
    line_start = text.rfind("\n", 0, first.start) + 1
    previous_start = text.rfind("\n", 0, max(line_start - 1, 0)) + 1 if line_start else 0
    if _QUOTED_PLAN_RE.search(text[previous_start : first.start]) is None:
        return 0
    blank = _BLANK_LINE_RE.search(text, first.end)
    return blank.start() if blank is not None else len(text)
