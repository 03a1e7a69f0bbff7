"""Conversion between plan ``Action``s and VirtualHome script lines.

``[PUTIN] <food_apple> (1001) <microwave> (297)`` is
``Action(name="putin", args=("food_apple (1001)", "microwave (297)"))``: lower-case
action names, each object as ``class (id)``, the canonical names plan parsers
map surface forms to. This module only converts text; it runs nothing.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

from lera_flow.action_schemas.plan import Action, Plan

_LINE = re.compile(r"^\s*\[(?P<action>[A-Za-z_]+)\]\s*(?P<rest>.*?)\s*$")
_OBJECT = re.compile(r"<(?P<name>[^<>]+)>\s*\(\s*(?P<id>-?\d+)\s*\)")
_ARG = re.compile(r"^\s*<?\s*(?P<name>[^<>()]+?)\s*>?\s*(?:\(\s*(?P<id>-?\d+)\s*\))?\s*$")


@dataclass(frozen=True)
class ObjectRef:
    """A script object: a class name and, usually, a node id."""

    name: str
    node_id: int | None

    def canonical(self) -> str:
        return self.name if self.node_id is None else f"{self.name} ({self.node_id})"

    def script(self) -> str:
        return f"<{self.name}> ({self.node_id if self.node_id is not None else '?'})"


def canonical_name(class_name: str, node_id: int) -> str:
    """The object name plans use: ``microwave (297)``."""
    return f"{class_name} ({node_id})"


def parse_arg(text: str) -> ObjectRef | None:
    """``microwave (297)``, ``<microwave> (297)`` or ``microwave`` -> ObjectRef; else None."""
    match = _ARG.match(text)
    if match is None:
        return None
    name = match.group("name").strip().lower().replace(" ", "_")
    node_id = match.group("id")
    return ObjectRef(name=name, node_id=int(node_id) if node_id is not None else None)


def action_from_line(line: str) -> Action:
    """``[OPEN] <microwave> (297)`` -> ``Action('open', ('microwave (297)',))``."""
    match = _LINE.match(line)
    if match is None:
        raise ValueError(f"not a VirtualHome script line: {line!r}")
    objects = [canonical_name(m.group("name"), int(m.group("id"))) for m in _OBJECT.finditer(match.group("rest"))]
    return Action(name=match.group("action").lower(), args=tuple(objects))


def plan_from_lines(lines: tuple[str, ...] | list[str]) -> Plan:
    return Plan(actions=tuple(action_from_line(line) for line in lines))


def line_from_refs(action_name: str, refs: list[ObjectRef]) -> str:
    """The simulator's script line for an action and resolved objects."""
    return " ".join([f"[{action_name.upper()}]"] + [r.script() for r in refs])


def line_from_action(action: Action) -> str:
    """``Action('open', ('microwave (297)',))`` -> ``[OPEN] <microwave> (297)``."""
    refs = [parse_arg(a) or ObjectRef(a, None) for a in action.args]
    return line_from_refs(action.name, refs)
