"""ChaOS changes to a real task's start graph, and the check that a change is a valid variant.

``candidates(kind, graph, plan)`` proposes changes of one kind for a task: a
container the script uses while it is open becomes closed (``closed``), an
appliance the script opens is switched on (``switched_on``), one it switches
on is unplugged (``unplugged``), an object it grabs is shut in a closed
container (``inside_closed_container``) or put on a surface in another room
(``moved``). ``check_variant`` plays the task through the environment protocol: the
ground-truth plan must fail, the Oracle must miss the goals whether it stops or
skips, and the reference repair (the plan the ``reference`` provider answers
with) must reach them.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Iterator, Literal

from lera_flow.action_schemas.plan import Action, Plan
from lera_flow.envs.base import StepOutcome
from lera_flow.envs.virtualhome.chaos_dataset import GraphChanges, StateChange
from lera_flow.envs.virtualhome.eai_tasks import ChangeKind, ExpectedFailure
from lera_flow.envs.virtualhome.env_graph_tasks import GraphTasksEnv
from lera_flow.envs.virtualhome.script import canonical_name, line_from_action, parse_arg

Edge = tuple[int, str, int]
_PLACEMENT = ("ON", "INSIDE", "CLOSE", "FACING")
_NOT_FURNITURE = {"Floors", "Floor", "Walls", "Ceiling", "Doors", "Windows", "Rooms"}


@dataclass(frozen=True)
class Candidate:
    subject: int
    description: str
    changes: GraphChanges


class _Graph:
    """Lookups over a graph dict as VirtualHome writes it."""

    def __init__(self, data: dict[str, Any]) -> None:
        self.nodes = {n["id"]: n for n in data["nodes"]}
        self.edges: list[Edge] = [(e["from_id"], e["relation_type"], e["to_id"]) for e in data["edges"]]
        self.rooms = {i for i, n in self.nodes.items() if n.get("category") == "Rooms"}
        self.room_of = {a: b for a, rel, b in self.edges if rel == "INSIDE" and b in self.rooms}
        self.character = min(i for i, n in self.nodes.items() if n["class_name"] == "character")

    def name(self, node_id: int) -> str:
        return canonical_name(self.nodes[node_id]["class_name"], node_id)

    def has(self, node_id: int, prop: str) -> bool:
        return prop in self.nodes[node_id].get("properties", ())

    def states(self, node_id: int) -> tuple[str, ...]:
        return tuple(self.nodes[node_id].get("states", ()))

    def shut_in(self, node_id: int) -> bool:
        return any(
            a == node_id and rel == "INSIDE" and b not in self.rooms and "CLOSED" in self.states(b)
            for a, rel, b in self.edges
        )

    def placement(self, node_id: int) -> tuple[Edge, ...]:
        """Edges that say where the node is (its own, and CLOSE edges towards it)."""
        return tuple(
            e for e in self.edges if (e[0] == node_id and e[1] in _PLACEMENT) or (e[2] == node_id and e[1] == "CLOSE")
        )


def _swap(states: tuple[str, ...], old: str, new: str) -> tuple[str, ...]:
    return tuple(sorted({s for s in states if s != old} | {new}))


def _plan_ids(plan: Plan, names: tuple[str, ...] | None = None) -> list[int]:
    ids = []
    for action in plan:
        if names is not None and action.name not in names:
            continue
        ref = parse_arg(action.args[0]) if action.args else None
        if ref is not None and ref.node_id is not None:
            ids.append(ref.node_id)
    return list(dict.fromkeys(ids))


def candidates(kind: ChangeKind, data: dict[str, Any], plan: Plan) -> list[Candidate]:
    """Changes of ``kind`` that touch what ``plan`` relies on, in a fixed order."""
    g = _Graph(data)
    used = [i for a in plan for i in _arg_ids(a.args) if i in g.nodes]
    grabbed = [i for i in _plan_ids(plan, ("grab",)) if i in g.nodes and g.has(i, "GRABBABLE")]
    if kind == "closed":
        holders = [b for a, rel, b in g.edges if rel == "INSIDE" and a in grabbed and b not in g.rooms]
        return _state_candidates(g, list(dict.fromkeys(used + holders)), "CAN_OPEN", "OPEN", "CLOSED",
                                 "is closed instead of open")
    if kind == "switched_on":
        return _state_candidates(g, _plan_ids(plan, ("open",)), "HAS_SWITCH", "OFF", "ON",
                                 "is switched on (it cannot be opened while on)")
    if kind == "unplugged":
        return _state_candidates(g, _plan_ids(plan, ("switchon",)), "HAS_PLUG", "PLUGGED_IN", "PLUGGED_OUT",
                                 "is unplugged")
    if kind == "inside_closed_container":
        return list(_shut_in_candidates(g, grabbed, set(used)))
    return list(_moved_candidates(g, grabbed, set(used)))


def _state_candidates(g: _Graph, ids: list[int], prop: str, old: str, new: str, text: str) -> list[Candidate]:
    """Each of ``ids`` that has ``prop`` and the state ``old``, with ``new`` instead."""
    return [
        Candidate(i, f"{g.name(i)} {text}", GraphChanges(set_states=(StateChange(node=i, states=_swap(g.states(i), old, new)),)))
        for i in ids
        if i in g.nodes and g.has(i, prop) and old in g.states(i)
    ]


def _arg_ids(args: tuple[str, ...]) -> list[int]:
    refs = (parse_arg(a) for a in args)
    return [r.node_id for r in refs if r is not None and r.node_id is not None]


def _relocated(g: _Graph, obj: int, edges: tuple[Edge, ...], states: tuple[StateChange, ...] = ()) -> GraphChanges:
    return GraphChanges(remove_edges=g.placement(obj), add_edges=edges, set_states=states)


def _shut_in_candidates(g: _Graph, grabbed: list[int], used: set[int]) -> Iterator[Candidate]:
    """Each grabbed object shut in a closed container, nearest rooms first (same room, then others)."""
    containers = [
        i for i, n in g.nodes.items()
        if {"CAN_OPEN", "CONTAINERS"} <= set(n.get("properties", ())) and "ON" not in g.states(i) and i in g.room_of
    ]
    for obj in grabbed:
        if g.shut_in(obj):
            continue
        room = g.room_of.get(obj)
        for box in sorted(containers, key=lambda c: (g.room_of[c] != room, c)):
            if box == obj or box in grabbed:
                continue
            edges = ((obj, "INSIDE", box), (obj, "INSIDE", g.room_of[box]), (obj, "CLOSE", box), (box, "CLOSE", obj))
            closed = StateChange(node=box, states=_swap(g.states(box), "OPEN", "CLOSED"))
            yield Candidate(obj, f"{g.name(obj)} is inside the closed {g.name(box)}", _relocated(g, obj, edges, (closed,)))


def _moved_candidates(g: _Graph, grabbed: list[int], used: set[int]) -> Iterator[Candidate]:
    """Each grabbed object put on a surface in another room."""
    surfaces = [
        i for i, n in g.nodes.items()
        if "SURFACES" in n.get("properties", ()) and i in g.room_of and n.get("category") not in _NOT_FURNITURE
        and not {"GRABBABLE", "CAN_OPEN"} & set(n.get("properties", ()))
    ]
    for obj in grabbed:
        room = g.room_of.get(obj)
        for surface in surfaces:
            if surface == obj or surface in used or g.room_of[surface] == room:
                continue
            edges = ((obj, "ON", surface), (obj, "INSIDE", g.room_of[surface]), (obj, "CLOSE", surface),
                     (surface, "CLOSE", obj))
            where = g.name(g.room_of[surface])
            yield Candidate(obj, f"{g.name(obj)} is on {g.name(surface)} in {where}, not where the plan expects it",
                            _relocated(g, obj, edges))


# -- the check -----------------------------------------------------------------------

TRIAL_TASK = 10**9
"""Task id under which ``check_variant`` tries a candidate."""


MAX_REPAIRS = 5
"""Repairs allowed in the reference check (the agent's default ``max_replans``)."""

OnFailure = Literal["skip", "stop", "repair"]


def check_variant(env: GraphTasksEnv, base_task: int, changes: GraphChanges) -> ExpectedFailure | None:
    """Where the ground-truth plan first fails under ``changes``, if the variant is valid:
    the Oracle misses the goals (stopping or skipping) and the reference repair reaches them."""
    spec = env.spec(base_task).model_copy(update={"task_id": TRIAL_TASK, "changes": changes})
    env.put_task(spec)
    failed, reached = play(env, TRIAL_TASK, "skip")
    if not failed or reached:
        return None
    if play(env, TRIAL_TASK, "stop")[1]:
        return None
    if not play(env, TRIAL_TASK, "repair")[1]:
        return None
    index, action, outcome = failed[0]  # skipping, the step index is the index in the script
    return ExpectedFailure(step=index, action=line_from_action(action), message=outcome.message)


def play(env: GraphTasksEnv, task_id: int, on_failure: OnFailure) -> tuple[list[tuple[int, Action, StepOutcome]], bool]:
    """Run a task's plan through the environment protocol as the agent would with a perfect
    checker: at a failed step ``skip`` it, ``stop``, or ``repair`` the rest of the plan with the
    plan the ``reference`` provider would answer (the environment's hints, parsed by the schema),
    at most ``MAX_REPAIRS`` times. Returns the failed steps (step index, action, outcome) and
    whether every goal holds at the end."""
    from lera_flow.action_schemas.parser import parse_plan
    from lera_flow.envs.virtualhome.schema import action_schema

    schema = action_schema()
    task = env.reset(task_id, 0)
    plan, position, repairs = task.plan, 0, 0
    failed: list[tuple[int, Action, StepOutcome]] = []
    step = -1
    while position < len(plan):
        action, step = plan[position], step + 1
        outcome = env.execute(action)
        if outcome.detected:
            if action.name == "done":
                break
            position += 1
            continue
        failed.append((step, action, outcome))
        if on_failure == "skip":
            position += 1
            continue
        if on_failure == "stop" or repairs == MAX_REPAIRS:
            break
        repairs += 1
        hints = env.reference_hints(action, Plan(actions=plan.actions[position:]))
        plan = parse_plan("\n".join(hints.plan), schema, task.vocabulary)
        position = 0
    return failed, all(goal.satisfied for goal in env.goal_status())
