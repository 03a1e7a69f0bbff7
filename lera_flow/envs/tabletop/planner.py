"""Symbolic blocks-world planning for the privileged ``reference`` hints.

The true scene is abstracted to "what rests on what" (a block on the table, in
a bowl or on another block; maybe one block in the gripper). A breadth-first
search over pick-and-place moves finds a shortest sequence that satisfies all
goal pairs without breaking satisfied ones for good: supports go before what
goes on them, a wrong block on top of a needed support is moved away first,
and a held block is put down first. ``place`` only targets blocks and bowls
(the action schema has no "table" target), so temporary spots are other
blocks or bowls. Reading the physical state is the environment's job.
"""

from __future__ import annotations

from collections import deque
from typing import Iterable, Sequence

from pydantic import BaseModel, ConfigDict

from lera_flow.envs.tabletop.tasks import GoalPair

TABLE = "table"
MAX_STACK = 3
"""At most this many blocks in one stack (the arm's carry height clears it)."""
MAX_EXPANSIONS = 200_000


class SymbolicState(BaseModel):
    """``supports[block]`` is ``"table"``, a bowl or a block; ``held`` is the block in the gripper."""

    model_config = ConfigDict(frozen=True)

    supports: dict[str, str]
    held: str | None = None


class Move(BaseModel):
    """Pick ``obj`` (unless it is already held) and place it on ``target``."""

    model_config = ConfigDict(frozen=True)

    obj: str
    target: str
    already_held: bool = False


def _chain(supports: dict[str, str], block: str) -> list[str]:
    """Everything under ``block``, nearest first (ends with a bowl or the table)."""
    out: list[str] = []
    current = supports.get(block)
    while current is not None and current != TABLE and current not in out:
        out.append(current)
        current = supports.get(current)
    return out


def holds(supports: dict[str, str], pair: GoalPair) -> bool:
    """The goal pair's object rests (directly or higher in a stack) on its support."""
    return pair.obj in supports and pair.support in _chain(supports, pair.obj)


def _clear(supports: dict[str, str], block: str) -> bool:
    return all(s != block for s in supports.values())


def _top_of_bowl(supports: dict[str, str], bowl: str) -> str:
    """The block a place into ``bowl`` lands on (the bowl itself when empty)."""
    in_bowl = [b for b in supports if bowl in _chain(supports, b)]
    for block in in_bowl:
        if _clear(supports, block):
            return block
    return bowl


def _stack_size(supports: dict[str, str], top: str) -> int:
    return 1 + sum(1 for s in _chain(supports, top) if s in supports)


def _apply(supports: dict[str, str], obj: str, target: str, bowls: frozenset[str]) -> dict[str, str] | None:
    new = dict(supports)
    new.pop(obj, None)
    landing = _top_of_bowl(new, target) if target in bowls else target
    if landing in new and _stack_size(new, landing) + 1 > MAX_STACK:
        return None
    new[obj] = landing
    return new


def _key(supports: dict[str, str], held: str | None) -> tuple:
    return (tuple(sorted(supports.items())), held)


def plan_moves(
    state: SymbolicState,
    goals: Sequence[GoalPair],
    blocks: Sequence[str],
    bowls: Iterable[str],
) -> list[Move] | None:
    """A shortest move list that makes every goal pair hold with the gripper empty; None if none."""
    bowl_set = frozenset(bowls)
    targets = list(blocks) + sorted(bowl_set)

    def solved(supports: dict[str, str], held: str | None) -> bool:
        return held is None and all(holds(supports, g) for g in goals)

    start = (dict(state.supports), state.held)
    if solved(*start):
        return []
    frontier: deque[tuple[dict[str, str], str | None, list[Move]]] = deque([(start[0], start[1], [])])
    seen = {_key(*start)}
    expansions = 0
    while frontier:
        supports, held, moves = frontier.popleft()
        expansions += 1
        if expansions > MAX_EXPANSIONS:
            return None
        candidates = [held] if held is not None else [b for b in blocks if b in supports and _clear(supports, b)]
        for obj in candidates:
            for target in targets:
                if target == obj or (target in supports and not _clear(supports, target) and target not in bowl_set):
                    continue
                if target not in bowl_set and target not in supports:
                    continue  # a held or missing block is no target
                new = _apply(supports, obj, target, bowl_set)
                if new is None:
                    continue
                key = _key(new, None)
                if key in seen:
                    continue
                seen.add(key)
                step = moves + [Move(obj=obj, target=target, already_held=obj == held)]
                if solved(new, None):
                    return step
                frontier.append((new, None, step))
    return None
