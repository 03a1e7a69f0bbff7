"""Find the action-like items in model text, before any grouping or checking.

``scan(text, known, bare)`` returns ``Item``s in text order: calls such as
``pick('cyan block')`` (quoted, smart-quoted or bare arguments), VirtualHome
script steps ``[PUTIN] <salmon> (1.311) <microwave> (297)`` and ``[STANDUP]``,
JSON or Python-repr objects ``{"action": "pick", "args": [...]}``, objects that
carry a plan in a string or list field (``{"action": "[walk] <book> (105)"}``,
``{"plan": [...]}``), objects keyed by action names as eai-eval asks models to
answer (``{"FIND": ["sink", 231], "PUTBACK": ["cup", 1000, "sink", 231]}``, in
key order, repeated keys kept), and argument-less action names written bare
(``done``).
Which items form the plan is ``lera_flow.action_schemas.blocks``; nothing here is
evaluated, and every loop is bounded by the text length.
"""

from __future__ import annotations

import json
import re
import unicodedata
from dataclasses import dataclass, field
from typing import Mapping, Sequence

from lera_flow.errors import PlanError

MAX_ITEMS = 2_000
"""Scanning stops (PlanError) after this many action-like items."""
MAX_DEPTH = 64
"""Deeper bracket nesting is rejected (no recursion is ever driven by model text)."""
MAX_ARGS = 8
_MAX_IDENT = 64

PLAN_KEYS = ("action", "actions", "plan", "steps", "next_action")
"""JSON fields whose string or list value is read as plan text."""
_NAME_KEYS = ("action", "name", "op", "verb", "skill")
_ARGS_KEYS = ("args", "arguments", "params", "parameters", "objects", "inputs")
_ARG_KEYS = ("object", "obj", "target", "arg", "argument", "item")

_CONTROL_RE = re.compile(r"[\x00-\x08\x0e-\x1f\x7f-\x9f]")
_FENCE_LINE_RE = re.compile(r"^[ \t]*(?:`{3,}|~{3,})[ \t]*[A-Za-z0-9_+.\-]*[ \t]*$", re.MULTILINE)
_FENCE_RUN_RE = re.compile(r"`{3,}|~{3,}")
_BRACKET_RE = re.compile(r"[(\[{]")
_NESTING_RE = re.compile(r"[()\[\]{}]")
_WS_RE = re.compile(r"\s*")
_IDENT_RE = re.compile(r"[A-Za-z_][A-Za-z0-9_]{0,63}")
_KEYWORD_RE = re.compile(r"[A-Za-z_][A-Za-z0-9_]{0,40}[ \t]*=(?!=)[ \t]*")
_STRINGS = {
    "'": re.compile(r"['\u2018\u2019]((?:[^'\u2018\u2019\\\n]|\\[^\n])*)['\u2018\u2019]"),
    '"': re.compile(r"[\"\u201c\u201d]((?:[^\"\u201c\u201d\\\n]|\\[^\n])*)[\"\u201c\u201d]"),
    "`": re.compile(r"`((?:[^`\\\n]|\\[^\n])*)`"),
    # quotes escaped inside a JSON string: "pick(\"cyan block\")"
    '\\"': re.compile(r'\\"((?:[^"\\\n])*)\\"'),
    "\\'": re.compile(r"\\'((?:[^'\\\n])*)\\'"),
}
_QUOTE_CLASS = {"'": "'", "\u2018": "'", "\u2019": "'", '"': '"', "\u201c": '"', "\u201d": '"', "`": "`"}
_UNESCAPE_RE = re.compile(r"\\([\\'\"`\u2018\u2019\u201c\u201d])")
_BARE_RE = re.compile(r"[^'\"\u2018\u2019\u201c\u201d`()\[\]{},\n\\]+(?:\(\d{1,9}\)[^'\"\u2018\u2019\u201c\u201d`()\[\]{},\n\\]*)*")
_SCRIPT_ID = r"\([ \t]*(?:\d{1,9}[ \t]*\.[ \t]*)?\d{1,9}[ \t]*\)"
_SCRIPT_RE = re.compile(
    r"\[[ \t]*([A-Za-z_][A-Za-z0-9_]{0,63})[ \t]*\]((?:[ \t]*<[^<>\n]{1,120}>(?:[ \t]*" + _SCRIPT_ID + r")?){0,8})"
)
_SCRIPT_ARG_RE = re.compile(r"<([^<>\n]{1,120})>(?:[ \t]*\([ \t]*(?:\d{1,9}[ \t]*\.[ \t]*)?(\d{1,9})[ \t]*\))?")
_BAD_ID_RE = re.compile(r"[ \t]*(\([^()\n]{0,40}\))")
_UPPER_WORD_RE = re.compile(r"[A-Z][A-Z0-9_]*")


@dataclass
class Item:
    """An action-like span of the text, before it is checked against the schema.

    ``pieces`` is set for a JSON object that carries a plan in a field: each
    piece is plan text to read, or an already-read object ``Item``.
    ``tentative`` marks a bare word or an unknown ``[VERB]``: an action only
    where it stands as a list entry of its own.
    """

    start: int
    end: int
    name: str
    args: list[str] = field(default_factory=list)
    error: str | None = None
    tentative: bool = False
    pieces: tuple["str | Item", ...] | None = None
    bracket: int | None = None
    """Position of the innermost ``[`` or ``{`` enclosing the item (None: top level)."""


def clean(text: str) -> str:
    """Drop format characters and code fences, normalise line ends, bound the nesting."""
    bad = _CONTROL_RE.search(text)
    if bad is not None:
        raise PlanError(f"output contains the control character U+{ord(bad.group()):04X} at offset {bad.start()}")
    if not text.isascii():
        text = "".join(ch for ch in text if unicodedata.category(ch) != "Cf")
    text = text.replace("\r\n", "\n").replace("\r", "\n")
    text = _FENCE_LINE_RE.sub("", text)
    text = _FENCE_RUN_RE.sub(" ", text)
    depth = deepest = 0
    for match in _NESTING_RE.finditer(text):
        depth = depth + 1 if match.group() in "([{" else max(0, depth - 1)
        if depth > deepest:
            deepest = depth
            if deepest > MAX_DEPTH:
                raise PlanError(f"output nests brackets more than {MAX_DEPTH} deep")
    return text


def scan(text: str, known: Mapping[str, str], bare: Sequence[str]) -> list[Item]:
    """Every action-like item of ``text`` in order (``known``: lowercase names -> actions;
    ``bare``: names of argument-less actions that may be written without brackets)."""
    items: list[Item] = []
    cursor = 0
    for match in _BRACKET_RE.finditer(text):
        pos = match.start()
        if pos < cursor:
            continue
        char = match.group()
        if char == "(":
            item = _call_at(text, pos, cursor, known)
        elif char == "[":
            item = _script_at(text, pos, known)
        else:
            item = _json_at(text, pos, known)
        if item is not None:
            items.append(item)
            cursor = item.end
            if len(items) > MAX_ITEMS:
                raise PlanError(f"output has more than {MAX_ITEMS} action-like items; a plan has at most 500 steps")
    return _with_bare_words(text, items, bare)


def _call_at(text: str, pos: int, cursor: int, known: Mapping[str, str]) -> Item | None:
    """The call whose ``(`` is at ``pos``, if an identifier precedes it."""
    end_ident = pos
    while end_ident > cursor and text[end_ident - 1] in " \t":
        end_ident -= 1
    start = end_ident
    while start > cursor and end_ident - start <= _MAX_IDENT and (text[start - 1].isalnum() or text[start - 1] == "_"):
        start -= 1
    while start < end_ident and text[start].isdigit():
        start += 1
    name = text[start:end_ident]
    if not name or end_ident - start > _MAX_IDENT:
        return None
    if end_ident != pos and name.lower() not in known:
        return None  # "work (I think)" is prose, "pick (x)" is a call
    args, end, error = _call_args(text, pos)
    if error is not None and name.lower() not in known:
        return None
    return Item(start=start, end=end, name=name, args=args, error=error)


def _call_args(text: str, pos: int) -> tuple[list[str], int, str | None]:
    """Arguments of the call whose ``(`` is at ``pos``: (args, end, error or None)."""
    args: list[str] = []
    p = _WS_RE.match(text, pos + 1).end()  # type: ignore[union-attr]
    if p < len(text) and text[p] == ")":
        return args, p + 1, None
    while True:
        keyword = _KEYWORD_RE.match(text, p)
        if keyword is not None:
            p = keyword.end()
        if p >= len(text):
            return args, p, "unclosed '(' in a call"
        value, p, error = _one_arg(text, p)
        if error is not None:
            return args, max(p, pos + 1), error
        args.append(value)
        if len(args) > MAX_ARGS:
            return args, p, f"more than {MAX_ARGS} arguments in a call"
        p = _WS_RE.match(text, p).end()  # type: ignore[union-attr]
        if p >= len(text):
            return args, p, "unclosed '(' in a call"
        if text[p] == ")":
            return args, p + 1, None
        if text[p] != ",":
            return args, p, f"expected ',' or ')' after argument {len(args)}, found {text[p]!r}"
        p = _WS_RE.match(text, p + 1).end()  # type: ignore[union-attr]
        if p < len(text) and text[p] == ")":
            return args, p + 1, None


def _one_arg(text: str, p: int) -> tuple[str, int, str | None]:
    char = text[p]
    key = _QUOTE_CLASS.get(char)
    if char == "\\" and text[p + 1 : p + 2] in ('"', "'"):
        key = "\\" + text[p + 1]
    if key is not None:
        found = _STRINGS[key].match(text, p)
        if found is None:
            return "", p, "unclosed quote in an argument"
        return _UNESCAPE_RE.sub(r"\1", found.group(1)), found.end(), None
    found = _BARE_RE.match(text, p)
    if found is None or not found.group().strip():
        return "", p, f"expected an argument, found {char!r}"
    return found.group().strip(), found.end(), None


def _script_at(text: str, pos: int, known: Mapping[str, str]) -> Item | None:
    """A VirtualHome script step ``[PUTIN] <salmon> (311) <microwave> (1.297)`` at ``pos``.

    Ids are written ``(297)`` or, as VirtualHome's own programs do, ``(1.297)``
    (the part after the dot is the node id). A bracketed verb without
    arguments is a step too (``[STANDUP]``); an unknown one counts only
    where it stands as a list entry of its own (``* [STOP]``), not in prose.
    """
    found = _SCRIPT_RE.match(text, pos)
    if found is None:
        return None
    name, tail = found.group(1), found.group(2)
    args = [f"{a.strip()} ({i})" if i else a.strip() for a, i in _SCRIPT_ARG_RE.findall(tail)]
    end = found.end()
    item = Item(start=pos, end=end, name=name, args=args)
    if tail.rstrip().endswith(">"):
        bad = _BAD_ID_RE.match(text, end)
        if bad is not None:  # "<kitchen> (1.2.3)": the id is what cannot be read
            last = args[-1] if args else ""
            item.error = f"cannot read the id {bad.group(1)!r} after <{last}>; write it as (201) or (1.201)"
            item.end = bad.end()
    if not args and name.lower() not in known:
        if _UPPER_WORD_RE.fullmatch(name) is None:
            return None  # "[note]" in prose
        item.tentative = True
    return item


def _json_at(text: str, pos: int, known: Mapping[str, str]) -> Item | None:
    """A JSON object (or its Python repr) at ``pos`` that names an action or carries a plan."""
    after = _WS_RE.match(text, pos + 1).end()  # type: ignore[union-attr]
    opener = text[after : after + 1]
    if opener == '"':
        try:
            value, end = _DECODER.raw_decode(text, pos)
        except ValueError:
            return None
        value = _normalised(value, known)
    elif opener in ("'", "\u2018", "\u2019"):
        found = _python_dict_at(text, pos)
        if found is None:
            return None
        value, end = found
    else:
        return None
    if not isinstance(value, dict):
        return None
    return object_item(value, pos, end, known)


class _Pairs(list):  # type: ignore[type-arg]
    """A JSON object as its (key, value) pairs, so that repeated keys survive decoding."""


_DECODER = json.JSONDecoder(object_pairs_hook=_Pairs)
_ACTION_KEYED = "\x00actions"
"""Key under which ``_normalised`` keeps the steps of an object keyed by action names."""


def _normalised(value: object, known: Mapping[str, str]) -> object:
    """Decoded JSON with objects as dicts; an object whose keys are all action names keeps
    its steps, in order, under ``_ACTION_KEYED``."""
    if isinstance(value, _Pairs):
        keys = [str(k).strip().lower() for k, _ in value]
        if keys and all(k in known for k in keys) and not set(keys) & set(_NAME_KEYS + PLAN_KEYS):
            return {_ACTION_KEYED: [(str(k), _normalised(v, known)) for k, v in value]}
        return {k: _normalised(v, known) for k, v in value}
    if isinstance(value, list):
        return [_normalised(v, known) for v in value]
    return value


def _keyed_steps(pairs: list[tuple[str, object]], pos: int, end: int) -> Item:
    """``{"FIND": ["sink", 231], "PUTBACK": ["cup", 1000, "sink", 231]}`` as steps: each value
    lists names, each followed by its id or not (``{"PUTIN": ["food_cheese", "freezer"]}``)."""
    steps: list[str | Item] = []
    for name, value in pairs:
        parts = value if isinstance(value, list) else [value]
        if not all(isinstance(p, (str, int)) and not isinstance(p, bool) for p in parts):
            steps.append(Item(pos, end, name, error=f"the objects of {name} must be names and ids, got {str(parts)[:40]}"))
            continue
        steps.append(Item(pos, end, name, _names_and_ids([str(p).strip() for p in parts])))
    return Item(pos, end, "actions", pieces=tuple(steps))


def _names_and_ids(parts: list[str]) -> list[str]:
    """``["cup", "1000", "sink"]`` -> ``["cup (1000)", "sink"]``: a name takes the id after it."""
    args: list[str] = []
    i = 0
    while i < len(parts):
        if i + 1 < len(parts) and _ID_ONLY_RE.fullmatch(parts[i + 1]) and not _ID_ONLY_RE.fullmatch(parts[i]):
            args.append(f"{parts[i]} ({parts[i + 1]})")
            i += 2
        else:
            args.append(parts[i])
            i += 1
    return args


_ID_ONLY_RE = re.compile(r"\d{1,9}")


_PY_TOKEN_RE = re.compile(r"[^\s,:\[\]{}'\"]{1,40}")
_PY_CONSTANTS: dict[str, object] = {"None": None, "True": True, "False": False, "null": None, "true": True, "false": False}
_NOTHING = object()


def _python_dict_at(text: str, pos: int) -> tuple[dict[str, object], int] | None:
    """A flat dict literal like ``{'action': 'pick', 'args': ['cyan block']}``, read without eval."""
    result: dict[str, object] = {}
    p = pos + 1
    for _ in range(16):
        p = _WS_RE.match(text, p).end()  # type: ignore[union-attr]
        key, p = _py_scalar(text, p)
        if not isinstance(key, str):
            return None
        p = _WS_RE.match(text, p).end()  # type: ignore[union-attr]
        if text[p : p + 1] != ":":
            return None
        p = _WS_RE.match(text, p + 1).end()  # type: ignore[union-attr]
        if text[p : p + 1] == "[":
            items: list[object] = []
            p = _WS_RE.match(text, p + 1).end()  # type: ignore[union-attr]
            while text[p : p + 1] != "]":
                if len(items) > MAX_ARGS:
                    return None
                item, p = _py_scalar(text, p)
                if item is _NOTHING:
                    return None
                items.append(item)
                p = _WS_RE.match(text, p).end()  # type: ignore[union-attr]
                if text[p : p + 1] == ",":
                    p = _WS_RE.match(text, p + 1).end()  # type: ignore[union-attr]
                elif text[p : p + 1] != "]":
                    return None
            value: object = items
            p += 1
        else:
            value, p = _py_scalar(text, p)
            if value is _NOTHING:
                return None
        result[key] = value
        p = _WS_RE.match(text, p).end()  # type: ignore[union-attr]
        if text[p : p + 1] == "}":
            return result, p + 1
        if text[p : p + 1] != ",":
            return None
        p += 1
    return None


def _py_scalar(text: str, p: int) -> tuple[object, int]:
    """A quoted string, number or constant at ``p`` (``_NOTHING`` if there is none)."""
    key = _QUOTE_CLASS.get(text[p : p + 1])
    if key is not None:
        found = _STRINGS[key].match(text, p)
        if found is None:
            return _NOTHING, p
        return _UNESCAPE_RE.sub(r"\1", found.group(1)), found.end()
    token = _PY_TOKEN_RE.match(text, p)
    if token is None:
        return _NOTHING, p
    raw = token.group()
    if raw in _PY_CONSTANTS:
        return _PY_CONSTANTS[raw], token.end()
    try:
        return (float(raw) if "." in raw else int(raw)), token.end()
    except ValueError:
        return _NOTHING, p


def object_item(value: dict[object, object], pos: int, end: int, known: Mapping[str, str]) -> Item | None:
    """The item a decoded mapping describes: ``{"action": "pick", "args": [...]}`` names an
    action; a plan in ``action``/``actions``/``plan``/``steps``/``next_action`` is read as text."""
    if _ACTION_KEYED in value:
        return _keyed_steps(value[_ACTION_KEYED], pos, end)  # type: ignore[arg-type]
    fields = {str(k).strip().lower(): v for k, v in value.items()}
    name_key = next((k for k in _NAME_KEYS if k in fields), None)
    if name_key is not None and isinstance(fields[name_key], str) and _IDENT_RE.fullmatch(fields[name_key].strip()):
        return _named_item(fields, fields[name_key].strip(), pos, end)
    plan_key = next((k for k in PLAN_KEYS if k in fields and isinstance(fields[k], (str, list, dict))), None)
    if plan_key is not None:
        return _plan_item(fields[plan_key], plan_key, pos, end, known)
    if name_key is not None:
        name = fields[name_key]
        if not isinstance(name, str):
            return Item(pos, end, repr(name)[:40], error=f"the action name must be a string, got {type(name).__name__}")
        return Item(pos, end, name[:40], error=f"the {name_key!r} field holds no action: {name[:40]!r}")
    return None


def _named_item(fields: dict[str, object], name: str, pos: int, end: int) -> Item:
    raw_args: object = None
    for key in _ARGS_KEYS:
        if key in fields:
            raw_args = fields[key]
            break
    else:
        singles = [fields[k] for k in _ARG_KEYS if k in fields]
        if singles:
            raw_args = singles
    if raw_args is None:
        args: list[object] = []
    elif isinstance(raw_args, str):
        args = [raw_args]
    elif isinstance(raw_args, dict):
        args = list(raw_args.values())
    elif isinstance(raw_args, list):
        args = raw_args
    else:
        return Item(pos, end, name, error=f"the arguments must be a list of names, got {type(raw_args).__name__}")
    if not all(isinstance(a, str) for a in args):
        bad = next(a for a in args if not isinstance(a, str))
        return Item(pos, end, name, error=f"arguments must be object names (strings), got {type(bad).__name__} {bad!r:.40}")
    return Item(pos, end, name, [_strip_quotes(str(a)) for a in args])


def _plan_item(value: object, key: str, pos: int, end: int, known: Mapping[str, str]) -> Item:
    """An item whose steps are read from a JSON field (a string, a list, or an object)."""
    pieces: list[str | Item] = []
    elements = value if isinstance(value, list) else [value]
    for element in elements[: MAX_ITEMS + 1]:
        if isinstance(element, str):
            pieces.append(element)
        elif isinstance(element, dict):
            inner = object_item(element, pos, end, known)
            if inner is None:
                return Item(pos, end, key, error=f"an object in the {key!r} field names no action")
            pieces.append(inner)
        else:
            shown = repr(element)[:40]
            return Item(pos, end, key, error=f"the {key!r} field must hold plan text or action objects, got {shown}")
    return Item(pos, end, key, pieces=tuple(pieces))


def _with_bare_words(text: str, items: list[Item], bare: Sequence[str]) -> list[Item]:
    """Add argument-less actions written without parentheses (``done``) between items."""
    if not bare:
        return items
    pattern = re.compile(
        r"(?<![\w(])(" + "|".join(re.escape(w) for w in sorted(bare, key=len, reverse=True)) + r")(?![\w(])(?=[ \t]*(?:[,\];\"'\u2019\u201d`\n]|\.?[ \t]*(?:\n|$)))",
        re.IGNORECASE,
    )
    spans = [(i.start, i.end) for i in items]
    merged: list[Item] = list(items)
    k = 0
    for match in pattern.finditer(text):
        while k < len(spans) and spans[k][1] <= match.start():
            k += 1
        if k < len(spans) and spans[k][0] < match.end():
            continue  # inside an item
        merged.append(Item(match.start(), match.end(), match.group(1), tentative=True))
    merged.sort(key=lambda i: i.start)
    return merged


def _strip_quotes(value: str) -> str:
    """``"'cyan block'"`` (quotes inside a JSON string) -> ``cyan block``."""
    text = value.strip()
    if len(text) >= 2 and _QUOTE_CLASS.get(text[0]) is not None and _QUOTE_CLASS.get(text[0]) == _QUOTE_CLASS.get(text[-1]):
        return text[1:-1]
    return text
