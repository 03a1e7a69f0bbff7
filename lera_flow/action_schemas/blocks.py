"""Which items of model text form the plan: plan blocks, and entries in them that are not actions.

A *plan block* is a list that holds a plan: a bracketed list (Python or JSON),
or consecutive lines that are list entries (numbered, bulleted, ``Step N:``,
table rows, or lines holding only actions). Items joined by list punctuation
belong together. Text between two items is classified:

- only list punctuation: the items are neighbours in one block;
- an entry of the same list that is not an action (``3. pause``, ``* wait``,
  ``'hello'`` between two elements of one bracket, a line of text directly
  between two entry lines, text after an action on its entry line): a *stray*
  entry, kept in the block so that it becomes a ``PlanError`` there;
- prose (a heading such as ``New plan:``, a paragraph after a blank line, the
  end of one bracketed list and the start of another): the blocks are separate.

A numbered list whose numbering continues across prose stays one block.
``choose_block`` picks the plan among several blocks; entries before the
first or after the last action of a block are checked too, and what the choice
leaves out is checked by ``lera_flow.action_schemas.coverage``. Reading the items
is ``lera_flow.action_schemas.scan``; checking them against the schema is
``lera_flow.action_schemas.parser``.
"""

from __future__ import annotations

import bisect
import re
from dataclasses import dataclass
from typing import Callable, Sequence, Union

from lera_flow.action_schemas.scan import Item
from lera_flow.errors import PlanError

_MARKER_RE = re.compile(
    r"""[ \t]*(?:\|[ \t]*)?(?:
        \d{1,4}[ \t]*[.):]  | \(\d{1,4}\)  | \d{1,4}(?=[ \t]*\|)
      | (?i:step)[ \t]*\d{1,4}[ \t]*[.):\-]?
      | [-*+\u2022\u00b7\u2023\u2013\u2014](?=[ \t]|$) | (?i:<li>)
    )""",
    re.VERBOSE,
)
_NUMBER_RE = re.compile(r"[ \t]*(?:\|[ \t]*)?(?:(?i:step)[ \t]*)?\(?(\d{1,4})")
_NOISE_RE = re.compile(
    r"""(?:
        \s+ | -> | => | \u2192 | \u21d2 | \\["']
      | [,;|\[\]"'`\u2018\u2019\u201c\u201d+*\-\u2022\u00b7\u2023\u2013\u2014]
      | <char\d{1,3}> | </?(?i:li|ol|ul|p|br|code|pre|td|th|tr|table|thead|tbody)[ \t]*/?>
      | \#[^\n]* | \.(?=\s|$)
    )+""",
    re.VERBOSE,
)
_LABEL_RE = re.compile(r"[ \t]*[#*_>\s]*[A-Za-z][^\n:()\[\]{}]{0,60}:(?=\s|$)")


@dataclass(frozen=True)
class Stray:
    """Text in a plan block where an action was expected."""

    text: str


Entry = Union[Item, Stray]


class _Text:
    """Line lookups over the cleaned text."""

    def __init__(self, text: str) -> None:
        self.text = text
        self.starts = [0] + [i + 1 for i, ch in enumerate(text) if ch == "\n"]

    def line_start(self, pos: int) -> int:
        return self.starts[bisect.bisect_right(self.starts, pos) - 1]

    def line_end(self, pos: int) -> int:
        end = self.text.find("\n", pos)
        return len(self.text) if end < 0 else end

    def line_of(self, pos: int) -> int:
        return bisect.bisect_right(self.starts, pos) - 1


def _content(segment: str, at_line_start: bool) -> str:
    """What is left of ``segment`` without a leading list marker and list punctuation."""
    if at_line_start:
        marker = _MARKER_RE.match(segment)
        if marker is not None:
            segment = segment[marker.end() :]
    return _NOISE_RE.sub(" ", segment).strip()


def _has_marker(line: str) -> bool:
    return _MARKER_RE.match(line) is not None


def line_marker(line: str) -> bool:
    """Whether ``line`` starts with a list marker (``3.``, ``-``, ``Step 2:``, a table cell)."""
    return _has_marker(line)


def _number(line: str) -> int | None:
    if not _has_marker(line):
        return None
    found = _NUMBER_RE.match(line)
    return int(found.group(1)) if found is not None else None


def _is_label(line: str) -> bool:
    return not _has_marker(line) and _LABEL_RE.match(line) is not None


def _without_label(segment: str) -> str:
    label = _LABEL_RE.match(segment)
    return segment[label.end() :] if label is not None and not _has_marker(segment) else segment


class _Grouper:
    """Classifies the text between consecutive items (see the module docstring)."""

    def __init__(self, text: str, items: Sequence[Item]) -> None:
        self.t = _Text(text)
        self.items = items
        self.first_on_line: dict[int, int] = {}
        for item in items:
            self.first_on_line.setdefault(self.t.line_of(item.start), item.start)

    def entry_line(self, item: Item) -> bool:
        """Whether the item's line is a list entry: it starts with a list marker, or only a
        label or list punctuation comes before its first item."""
        text = self.t.text
        start = self.t.line_start(item.start)
        prefix = text[start : self.first_on_line[self.t.line_of(item.start)]]
        return _has_marker(prefix) or not _content(_without_label(prefix), at_line_start=True)

    def classify(self, a: Item, b: Item) -> tuple[str, str]:
        """``("join" | "stray" | "prose", stray text)`` for the text between items ``a`` and ``b``."""
        text = self.t.text
        gap = text[a.end : b.start]
        segments = gap.split("\n")
        contents = [_content(s, at_line_start=i > 0) for i, s in enumerate(segments)]
        found = next((c for c in contents if c), "")
        same_bracket = a.bracket is not None and a.bracket == b.bracket
        if len(segments) == 1:
            if not found:
                return "join", ""
            if same_bracket:
                return "stray", found
            if a.bracket is not None or b.bracket is not None or not self.entry_line(a):
                return "prose", ""
            return "stray", found
        if not (self.entry_line(a) and self.entry_line(b)) and not same_bracket:
            return "prose", ""
        if not found:
            return "join", ""
        if same_bracket:
            return "stray", found
        line_a = text[self.t.line_start(a.start) : self.t.line_end(a.start)]
        line_b = text[self.t.line_start(b.start) : self.t.line_end(b.start)]
        numbers = (_number(line_a), _number(line_b))
        continued = numbers[0] is not None and numbers[1] == numbers[0] + 1
        middle = segments[1:-1]
        if any(_has_marker(s) and _content(s, True) for s in middle + [segments[-1]]):
            return "stray", found
        if contents[0]:
            return "stray", found  # text after an action on its entry line
        headed = any(_is_label(s) for s in middle) or _is_label(segments[-1])
        paragraph = any(not s.strip() for s in middle)
        if (headed or paragraph) and not continued:
            return "prose", ""
        return "stray", found

    def edges(self, block: list[Entry]) -> list[Entry]:
        """``block`` with stray entries found before its first or after its last action."""
        first, last = block[0], block[-1]
        assert isinstance(first, Item) and isinstance(last, Item)
        text = self.t.text
        lead: list[Entry] = []
        tail: list[Entry] = []
        if first.bracket is not None and first.bracket == last.bracket:
            before = _content(text[first.bracket + 1 : first.start], at_line_start=False)
            if before:
                lead.append(Stray(before))
            close = _closing(text, last.end)
            after = _content(text[last.end : close], at_line_start=False)
            if after:
                tail.append(Stray(after))
            return lead + block + tail
        if self.entry_line(first):
            start = self.t.line_start(first.start)
            while start > 0:
                line_start = self.t.line_start(start - 1)
                line = text[line_start : start - 1]
                if not (_has_marker(line) and _content(line, True)):
                    break
                lead.insert(0, Stray(_content(line, True)))
                start = line_start
        if self.entry_line(last) and last.bracket is None:
            end = self.t.line_end(last.end)  # text after the last action on its line is prose
            while end < len(text):
                line_end = self.t.line_end(end + 1)
                line = text[end + 1 : line_end]
                if not (_has_marker(line) and _content(line, True)):
                    break
                tail.append(Stray(_content(line, True)))
                end = line_end
        return lead + block + tail


def _closing(text: str, pos: int) -> int:
    """Where the bracket open at ``pos`` closes (the end of the text if it never does)."""
    depth = 0
    for i in range(pos, len(text)):
        char = text[i]
        if char in "[{":
            depth += 1
        elif char in "]}":
            if depth == 0:
                return i
            depth -= 1
    return len(text)


def _with_brackets(text: str, items: list[Item]) -> list[Item]:
    """Set each item's innermost enclosing ``[``/``{`` from the text between items."""
    stack: list[int] = []
    cursor = 0
    for item in items:
        for i in range(cursor, item.start):
            char = text[i]
            if char in "[{":
                stack.append(i)
            elif char in "]}" and stack:
                stack.pop()
        item.bracket = stack[-1] if stack else None
        cursor = item.end
    return items


def _keep_tentative(text: str, items: list[Item]) -> list[Item]:
    """Drop bare words and unknown ``[VERB]``s that do not stand as list entries of their own."""
    t = _Text(text)
    kept: list[Item] = []
    for index, item in enumerate(items):
        if not item.tentative:
            kept.append(item)
            continue
        line = text[t.line_start(item.start) : item.start] + " " + text[item.end : t.line_end(item.end)]
        alone = not _content(_without_label(line), at_line_start=True)
        neighbours = [items[j] for j in (index - 1, index + 1) if 0 <= j < len(items) and not items[j].tentative]
        joined = any(
            not _content(text[min(n.end, item.end) : max(n.start, item.start)], at_line_start=False)
            and "\n" not in text[min(n.end, item.end) : max(n.start, item.start)]
            for n in neighbours
        )
        if alone or joined:
            kept.append(item)
    return kept


def plan_blocks(text: str, items: list[Item]) -> tuple[list[list[Entry]], "_Grouper"]:
    """The blocks of ``items``, each a list of items and stray entries, in text order."""
    items = _with_brackets(text, _keep_tentative(text, items))
    grouper = _Grouper(text, items)
    blocks: list[list[Entry]] = []
    current: list[Entry] = []
    previous: Item | None = None
    for item in items:
        if previous is not None:
            kind, found = grouper.classify(previous, item)
            if kind == "prose":
                blocks.append(current)
                current = []
            elif kind == "stray":
                current.append(Stray(found))
        current.append(item)
        previous = item
    if current:
        blocks.append(current)
    return blocks, grouper


def choose_block(
    text: str, items: list[Item], ends_plan: Callable[[Item], bool]
) -> tuple[list[Entry], list[list[Entry]]]:
    """The block that holds the plan, with its stray entries (empty: no items at all), and
    every block found (``lera_flow.action_schemas.coverage`` checks what the choice left out).

    Preference: a block whose last action ends the plan (``ends_plan``), then
    one with more than one entry, then the last. A lone one-step block among
    several is an error rather than a guess.
    """
    blocks, grouper = plan_blocks(text, items)
    if not blocks:
        return [], []

    def score(indexed: tuple[int, list[Entry]]) -> tuple[bool, bool, int]:
        index, block = indexed
        last = block[-1]
        return (isinstance(last, Item) and ends_plan(last), len(block) > 1, index)

    best = max(enumerate(blocks), key=score)[1]
    if len(best) == 1 and len(blocks) > 1:
        for block in blocks:  # a broken call is the likelier reason the list fell apart
            for step, entry in enumerate(block):
                if isinstance(entry, Item) and entry.error is not None:
                    raise PlanError(f"{entry.error} ({entry.name[:40]})", step=step)
        raise PlanError(
            f"cannot tell which actions form the plan: found {len(blocks)} separate action fragments; "
            "write the plan as one list"
        )
    return grouper.edges(best), blocks
