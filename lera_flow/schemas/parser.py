"""Turn model text into a typed ``Plan``: tolerant in what it reads, strict in what it returns.

``parse_plan`` finds action items anywhere in the text -- calls such as
``pick('cyan block')`` (quoted, smart-quoted or bare arguments; inside a Python
or JSON list, one per line, numbered, bulleted, comma-separated, in code
fences), JSON objects ``{"action": "pick", "args": ["cyan block"]}`` and
VirtualHome script lines ``[PUTIN] <salmon> (311) <microwave> (297)`` -- groups
items that are separated only by list punctuation into runs, and takes the
plan-like run (ending with the schema's final action, more than one step,
else the last; a lone one-step fragment among several is an error). Each
item must name a known action or alias with the right number of arguments
from the episode's vocabulary, or a ``PlanError`` names the step and the
reason. Nothing is ever evaluated; input is capped at
``MAX_TEXT_CHARS`` and scanned in linear time.
"""

from __future__ import annotations

import difflib
import json
import re
import unicodedata
from dataclasses import dataclass, field

from lera_flow.errors import PlanError
from lera_flow.schemas.action_schema import ActionSchema
from lera_flow.schemas.plan import Action, Plan
from lera_flow.schemas.vocabulary import ObjectTable, Vocabulary

MAX_TEXT_CHARS = 256_000
"""Longer model output is rejected outright ("output too long")."""
MAX_STEPS = 500
MAX_ITEMS = 2_000
"""Scanning stops (PlanError) after this many action-like items."""
MAX_DEPTH = 64
"""Deeper bracket nesting is rejected (no recursion is ever driven by model text)."""
MAX_ARGS = 8
_MAX_IDENT = 64

_CONTROL_RE = re.compile(r"[\x00-\x08\x0e-\x1f\x7f-\x9f]")
_FENCE_LINE_RE = re.compile(r"^[ \t]*(?:`{3,}|~{3,})[ \t]*[A-Za-z0-9_+.\-]*[ \t]*$", re.MULTILINE)
_FENCE_RUN_RE = re.compile(r"`{3,}|~{3,}")
_BRACKET_RE = re.compile(r"[(\[{]")
_NESTING_RE = re.compile(r"[()\[\]{}]")
_WS_RE = re.compile(r"\s*")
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
_SCRIPT_RE = re.compile(
    r"\[[ \t]*([A-Za-z_][A-Za-z0-9_]{0,63})[ \t]*\]((?:[ \t]*<[^<>\n]{1,120}>(?:[ \t]*\(\d{1,9}\))?){0,8})"
)
_SCRIPT_ARG_RE = re.compile(r"<([^<>\n]{1,120})>(?:[ \t]*\((\d{1,9})\))?")
_ANGLE_ARG_RE = re.compile(r"^<([^<>]*)>\s*(?:\((\d{1,9})\))?$")
_SEPARATOR_RE = re.compile(
    r"""(?:
        -> | => | \u2192 | \u21d2 | \\["']
      | \s | [,;|\[\]"'`\u2018\u2019\u201c\u201d+*\-\u2022\u00b7\u2023\u2013\u2014]
      | \d{1,4}[.):]? | (?i:step)[ \t]*\d{1,4}[ \t]*[.):\-]?
      | <char\d{1,3}> | </?(?:li|ol|ul|p|br|code|pre|td|tr)[ \t]*/?> | \#[^\n]* | \.(?=\s|$)
    )*+""",
    re.VERBOSE,
)
_LIST_START_RE = re.compile(
    r"[ \t]*(?:\d{1,4}[.)]|[-*+\u2022]|(?i:step)[ \t]*\d{1,4}[ \t]*[.):\-]?|.*[\[\"'])[ \t]*"
)
_NAME_KEYS = ("action", "name", "op", "verb", "skill")
_ARGS_KEYS = ("args", "arguments", "params", "parameters", "objects", "inputs")
_ARG_KEYS = ("object", "obj", "target", "arg", "argument", "item")


@dataclass
class _Item:
    """An action-like span of the text, before it is checked against the schema."""

    start: int
    end: int
    name: str
    args: list[str] = field(default_factory=list)
    error: str | None = None
    bare: bool = False


def parse_plan(
    text: str, schema: ActionSchema, objects: Vocabulary, *, require_end: bool | None = None
) -> Plan:
    """Parse model output into a ``Plan`` over ``objects``, or raise ``PlanError``.

    ``require_end`` (default: whether the schema sets ``ends_with``) demands
    that the plan ends with the schema's final action (e.g. ``done()``).
    A bad vocabulary (not model output) raises ``UsageError``.
    """
    if not isinstance(text, str):
        raise PlanError(f"model output must be text, got {type(text).__name__}")
    if len(text) > MAX_TEXT_CHARS:
        raise PlanError(f"output too long ({len(text)} characters; at most {MAX_TEXT_CHARS})")
    table = ObjectTable(objects)
    clean = _clean(text)
    items = _scan(clean, schema)
    run = _choose_run(items, clean, schema)
    if not run:
        raise PlanError("empty plan: no actions found in the output")
    if len(run) > MAX_STEPS:
        raise PlanError(f"plan too long ({len(run)} steps; at most {MAX_STEPS})")
    actions = [_resolve(step, item, schema, table) for step, item in enumerate(run)]
    end = schema.ends_with
    if end is not None and (require_end if require_end is not None else True):
        for step, action in enumerate(actions[:-1]):
            if action.name == end:
                raise PlanError(f"{end}() must be the last action, found it at step {step + 1}", step=step)
        if actions[-1].name != end:
            raise PlanError(f"the plan must end with {end}()", step=len(actions))
    return Plan(actions=tuple(actions))


def _clean(text: str) -> str:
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


def _scan(text: str, schema: ActionSchema) -> list[_Item]:
    known = schema.action_names
    items: list[_Item] = []
    cursor = 0
    for match in _BRACKET_RE.finditer(text):
        pos = match.start()
        if pos < cursor:
            continue
        char = match.group()
        item: _Item | None = None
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
                raise PlanError(f"output has more than {MAX_ITEMS} action-like items; a plan has at most {MAX_STEPS} steps")
    return _with_bare_words(text, items, schema)


def _call_at(text: str, pos: int, cursor: int, known: dict[str, str]) -> _Item | None:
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
    return _Item(start=start, end=end, name=name, args=args, error=error)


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


def _script_at(text: str, pos: int, known: dict[str, str]) -> _Item | None:
    """A VirtualHome script step ``[PUTIN] <salmon> (311) <microwave> (297)`` at ``pos``."""
    found = _SCRIPT_RE.match(text, pos)
    if found is None:
        return None
    name, tail = found.group(1), found.group(2)
    args = [f"{a.strip()} ({i})" if i else a.strip() for a, i in _SCRIPT_ARG_RE.findall(tail)]
    if not args and name.lower() not in known:
        return None  # "[note]" in prose
    return _Item(start=pos, end=found.end(), name=name, args=args)


def _json_at(text: str, pos: int, known: dict[str, str]) -> _Item | None:
    """A JSON object ``{"action": ..., "args": [...]}`` (or its Python repr) at ``pos``."""
    after = _WS_RE.match(text, pos + 1).end()  # type: ignore[union-attr]
    opener = text[after : after + 1]
    if opener == '"':
        try:
            value, end = json.JSONDecoder().raw_decode(text, pos)
        except ValueError:
            return None
    elif opener in ("'", "\u2018", "\u2019"):
        found = _python_dict_at(text, pos)
        if found is None:
            return None
        value, end = found
    else:
        return None
    if not isinstance(value, dict):
        return None
    return _object_item(value, pos, end, known)


_PY_TOKEN_RE = re.compile(r"[^\s,:\[\]{}'\"]{1,40}")
_PY_CONSTANTS: dict[str, object] = {"None": None, "True": True, "False": False, "null": None, "true": True, "false": False}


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


_NOTHING = object()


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


def _object_item(value: dict[object, object], pos: int, end: int, known: dict[str, str]) -> _Item | None:
    """The action item a decoded ``{"action": ..., "args": ...}`` mapping describes."""
    fields = {str(k).strip().lower(): v for k, v in value.items()}
    name_key = next((k for k in _NAME_KEYS if k in fields), None)
    if name_key is None:
        return None
    name = fields[name_key]
    if not isinstance(name, str):
        return _Item(pos, end, repr(name)[:40], error=f"the action name must be a string, got {type(name).__name__}")
    raw_args: object = None
    for key in _ARGS_KEYS:
        if key in fields:
            raw_args = fields[key]
            break
    else:
        singles = [fields[k] for k in _ARG_KEYS if k in fields]
        if singles:
            raw_args = singles
        elif "(" in name:
            call = _call_at(name, name.index("("), 0, known)
            if call is not None and call.end == len(name.rstrip()):
                return _Item(pos, end, call.name, call.args, call.error)
    if raw_args is None:
        args: list[object] = []
    elif isinstance(raw_args, str):
        args = [raw_args]
    elif isinstance(raw_args, dict):
        args = list(raw_args.values())
    elif isinstance(raw_args, list):
        args = raw_args
    else:
        return _Item(pos, end, name, error=f"the arguments must be a list of names, got {type(raw_args).__name__}")
    if not all(isinstance(a, str) for a in args):
        bad = next(a for a in args if not isinstance(a, str))
        return _Item(pos, end, name, error=f"arguments must be object names (strings), got {type(bad).__name__} {bad!r:.40}")
    return _Item(pos, end, name, [_strip_quotes(str(a)) for a in args])


def _with_bare_words(text: str, items: list[_Item], schema: ActionSchema) -> list[_Item]:
    """Add argument-less actions written without parentheses (``done``) between items."""
    words = [w for w, canon in schema.action_names.items() if not schema.actions[canon].args]
    if not words:
        return items
    pattern = re.compile(
        r"(?<![\w(])(" + "|".join(re.escape(w) for w in sorted(words, key=len, reverse=True)) + r")(?![\w(])(?=[ \t]*(?:[,\];\"'\u2019\u201d`\n]|\.?[ \t]*(?:\n|$)))",
        re.IGNORECASE,
    )
    spans = [(i.start, i.end) for i in items]
    merged: list[_Item] = list(items)
    k = 0
    for match in pattern.finditer(text):
        while k < len(spans) and spans[k][1] <= match.start():
            k += 1
        if k < len(spans) and spans[k][0] < match.end():
            continue  # inside an item
        merged.append(_Item(match.start(), match.end(), match.group(1), bare=True))
    merged.sort(key=lambda i: i.start)
    return merged


def _choose_run(items: list[_Item], text: str, schema: ActionSchema) -> list[_Item]:
    runs: list[list[_Item]] = []
    current: list[_Item] = []
    for item in items:
        joined = bool(current) and _SEPARATOR_RE.fullmatch(text, current[-1].end, item.start) is not None
        if joined:
            current.append(item)
            continue
        if current:
            runs.append(current)
        current = [item] if not item.bare or _starts_a_list(text, item.start) else []
    if current:
        runs.append(current)
    if not runs:
        return []
    end = schema.ends_with

    def score(indexed: tuple[int, list[_Item]]) -> tuple[bool, bool, int]:
        index, run = indexed
        last = schema.action_names.get(run[-1].name.lower())
        return (end is not None and last == end, len(run) > 1, index)

    best = max(enumerate(runs), key=score)[1]
    if len(best) == 1 and len(runs) > 1:
        for run in runs:  # a broken call is the likelier reason the list fell apart
            for step, item in enumerate(run):
                if item.error is not None:
                    raise PlanError(f"{item.error} ({item.name[:40]})", step=step)
        raise PlanError(
            f"cannot tell which actions form the plan: found {len(runs)} separate action fragments; "
            "write the plan as one list"
        )
    return best


def _starts_a_list(text: str, pos: int) -> bool:
    """Whether a bare word at ``pos`` opens a list: ``1. done``, ``- done``, ``[done]``."""
    line = text[text.rfind("\n", 0, pos) + 1 : pos]
    return _LIST_START_RE.fullmatch(line) is not None


def _resolve(step: int, item: _Item, schema: ActionSchema, table: ObjectTable) -> Action:
    if item.error is not None:
        raise PlanError(f"{item.error} ({item.name[:40]})", step=step)
    raw = item.name.strip()
    name = schema.action_names.get(raw.lower())
    if name is None:
        raise PlanError(_unknown_action(raw, schema), step=step)
    spec = schema.actions[name]
    if len(item.args) != len(spec.args):
        raise PlanError(
            f"{name} takes {len(spec.args)} argument(s) {spec.signature(name)}, got {len(item.args)}",
            step=step,
        )
    args: list[str] = []
    for value in item.args:
        try:
            args.append(_lookup(value, table))
        except ValueError as exc:
            raise PlanError(f"{exc} in {name}()", step=step) from None
    return Action(name=name, args=tuple(args))


def _lookup(value: str, table: ObjectTable) -> str:
    """Resolve ``value`` as written, else as ``<microwave> (297)`` -> ``microwave (297)``."""
    try:
        return table.resolve(value)
    except ValueError:
        angle = _ANGLE_ARG_RE.match(value.strip())
        if angle is None:
            raise
        inner = angle.group(1).strip()
        return table.resolve(f"{inner} ({angle.group(2)})" if angle.group(2) else inner)


def _strip_quotes(value: str) -> str:
    """``"'cyan block'"`` (quotes inside a JSON string) -> ``cyan block``."""
    text = value.strip()
    if len(text) >= 2 and _QUOTE_CLASS.get(text[0]) is not None and _QUOTE_CLASS.get(text[0]) == _QUOTE_CLASS.get(text[-1]):
        return text[1:-1]
    return text


def _unknown_action(raw: str, schema: ActionSchema) -> str:
    shown = raw if len(raw) <= 40 else raw[:40] + "…"
    message = f"unknown action {shown!r}"
    if not raw.isascii():
        message += " (it contains non-ASCII look-alike characters)"
    hint = difflib.get_close_matches(raw.lower(), list(schema.action_names), n=1, cutoff=0.6)
    if hint:
        message += f"; did you mean {schema.action_names[hint[0]]!r}?"
    else:
        message += "; available: " + ", ".join(schema.actions)
    return message
