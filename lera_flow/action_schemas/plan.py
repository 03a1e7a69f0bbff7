"""Typed plans: ``Action`` and ``Plan`` values shared by every part of lera-flow.

An ``Action`` is a name with positional string arguments; a ``Plan`` is an
ordered tuple of them. Both are frozen pydantic models, hashable and picklable.
Parsing model text into a plan is ``lera_flow.action_schemas.parser``; checking it
symbolically is ``lera_flow.action_schemas.validator``.
"""

from __future__ import annotations

from typing import Iterator, Sequence

from pydantic import BaseModel, ConfigDict


class Action(BaseModel):
    """One plan step, e.g. ``pick('cyan block')``."""

    model_config = ConfigDict(frozen=True)

    name: str
    args: tuple[str, ...] = ()

    def __str__(self) -> str:
        inner = ", ".join(repr(a) for a in self.args)
        return f"{self.name}({inner})"

    @classmethod
    def of(cls, name: str, *args: str) -> "Action":
        return cls(name=name, args=tuple(args))


class Plan(BaseModel):
    """An ordered sequence of actions."""

    model_config = ConfigDict(frozen=True)

    actions: tuple[Action, ...] = ()

    def __iter__(self) -> Iterator[Action]:  # type: ignore[override]
        return iter(self.actions)

    def __len__(self) -> int:
        return len(self.actions)

    def __getitem__(self, index: int) -> Action:
        return self.actions[index]

    def __str__(self) -> str:
        return ", ".join(str(a) for a in self.actions)

    @classmethod
    def of(cls, actions: Sequence[Action]) -> "Plan":
        return cls(actions=tuple(actions))
