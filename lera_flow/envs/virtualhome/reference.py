"""The privileged reference replanner's plan: a correct script from the TRUE state.

``reference_actions`` (ChaOS suite) looks at the real graph (where the object
is, whether it is shut in a closed container, whether the goal appliance is
open, on or unplugged) and writes the remaining steps that reach the
episode's goals, e.g. SWITCHOFF before OPEN, PLUGIN before SWITCHON, OPEN the
cupboard before GRAB. ``repair_plan`` (any task) runs the remaining plan on a
copy of the true state and, at each step that fails, inserts what the state
shows is missing (stand up, walk there, open the container it is shut in,
switch off, plug in, turn to it) or drops a step whose effect already holds.
Both are shown only to the ``reference`` provider, never to a real model.
"""

from __future__ import annotations

from typing import Any, Sequence

from lera_flow.action_schemas.plan import Action
from lera_flow.envs.virtualhome.executor import CheckedExecutor
from lera_flow.envs.virtualhome.script import parse_arg
from lera_flow.envs.virtualhome.state_view import NodeInfo, StateView


def _act(name: str, *nodes: NodeInfo) -> Action:
    return Action(name=name, args=tuple(n.name for n in nodes))


def reference_actions(
    view: StateView, object_id: int, container_id: int, needs_on: bool
) -> list[Action]:
    """Steps that put the object into the closed container (switched on if ``needs_on``)."""
    obj = view.node(object_id)
    container = view.node(container_id)
    if obj is None or container is None:
        return []
    steps: list[Action] = []
    is_on = "ON" in container.states
    near_container = False
    if not view.has_edge(object_id, "INSIDE", container_id):
        if not view.is_held(object_id):
            shut_in = view.closed_container_of(object_id)
            if shut_in is not None:
                steps.append(_act("walk", shut_in))
                if "ON" in shut_in.states:
                    steps.append(_act("switchoff", shut_in))
                steps.append(_act("open", shut_in))
            else:
                steps.append(_act("walk", obj))
            steps.append(_act("grab", obj))
        steps.append(_act("walk", container))
        near_container = True
        if is_on:
            steps.append(_act("switchoff", container))
            is_on = False
        if "OPEN" not in container.states:
            steps.append(_act("open", container))
        steps.append(_act("putin", obj, container))
        steps.append(_act("close", container))
    elif "OPEN" in container.states:
        steps.append(_act("walk", container))
        near_container = True
        steps.append(_act("close", container))
    if needs_on and not is_on:
        if not near_container:
            steps.append(_act("walk", container))
        if "PLUGGED_OUT" in container.states:
            steps.append(_act("plugin", container))
        steps.append(_act("switchon", container))
    return steps


def scene_facts(view: StateView, object_id: int, container_id: int) -> list[str]:
    """Short true statements about the objects that matter for the goal."""
    facts: list[str] = []
    container = view.node(container_id)
    if container is not None:
        facts.append(f"{container.name} is {', '.join(sorted(container.states)).lower()}")
    obj = view.node(object_id)
    if obj is not None:
        if view.is_held(object_id):
            facts.append(f"the agent holds {obj.name}")
        shut_in = view.closed_container_of(object_id)
        if shut_in is not None:
            facts.append(f"{obj.name} is inside {shut_in.name}, which is closed")
        for support in view.supports_of(object_id):
            facts.append(f"{obj.name} is on {support.name}")
    return facts


_ALREADY = {
    "open": "OPEN", "close": "CLOSED", "switchon": "ON", "switchoff": "OFF",
    "plugin": "PLUGGED_IN", "plugout": "PLUGGED_OUT",
}
"""A step whose object is already in this state has nothing left to do."""
_WALKING = {"walk", "run", "find"}
_NEEDS_ACCESS = {"grab", "touch", "watch", "push", "pull", "move"}
_NEEDS_FACING = {"lookat", "pointat", "watch"}
_NEEDS_HOLDING = {"drink", "read", "drop", "release", "puton", "putback", "putin", "pour", "putobjback"}
_NEEDS_CLOSE_FIRST = {
    "grab", "open", "close", "switchon", "switchoff", "plugin", "plugout", "touch", "type", "wipe",
    "wash", "rinse", "scrub", "squeeze", "push", "pull", "move", "sit", "lie", "cut", "eat",
}
MAX_FIXES = 12


def repair_plan(state: Any, character_id: int, remaining: Sequence[Action], executor: CheckedExecutor) -> list[Action]:
    """``remaining`` made to run from ``state``: each failing step gets the steps the
    state shows are missing, or is dropped when its effect already holds. A step
    nothing can fix is left in place (the plan then fails where it failed)."""
    plan = list(remaining)
    sim = state.change_state([], in_place=False)  # a private copy; the true state is untouched
    index = fixes = 0
    while index < len(plan) and fixes <= MAX_FIXES:
        outcome, sim = executor.step(sim, plan[index])
        if outcome.success:
            index += 1
            continue
        fix = _fix(StateView(sim, character_id), plan[index])
        fixes += 1
        if fix is None:
            break
        plan[index : index + 1] = fix
    return plan


def _fix(view: StateView, action: Action) -> list[Action] | None:
    """What to run instead of the failed ``action`` (it included), or None if nothing helps."""
    nodes = [_node(view, arg) for arg in action.args]
    if any(n is None for n in nodes):
        return None
    name = action.name
    obj = nodes[0] if nodes else None
    seated = bool({"SITTING", "LYING"} & view.agent_states())
    if name in _WALKING:
        return [Action(name="standup"), action] if seated else None
    if obj is None:
        return [] if name in ("standup", "wakeup", "sleep") and not seated else None
    if _ALREADY.get(name) in obj.states or (name == "grab" and view.is_held(obj.id)):
        return []
    stand = [Action(name="standup")] if seated else []
    if name in _NEEDS_HOLDING and not view.is_held(obj.id):
        return stand + [_act("walk", obj), _act("grab", obj), action]
    shut_in = view.closed_container_of(obj.id)
    if shut_in is not None and (name in _NEEDS_ACCESS or name in _NEEDS_HOLDING):
        return stand + [_act("walk", shut_in), *_switched_off(shut_in), _act("open", shut_in), action]
    target = nodes[-1] if name in ("putin", "putback", "pour") else obj
    if target is not None and not view.reachable(target.id) and (name in _NEEDS_CLOSE_FIRST or target is not obj):
        return stand + [_act("walk", target), action]
    if name == "open" and "ON" in obj.states:
        return [_act("switchoff", obj), action]
    if name == "switchon" and "PLUGGED_OUT" in obj.states:
        return [_act("plugin", obj), action]
    if name == "switchon" and "OPEN" in obj.states and "CAN_OPEN" in obj.properties:
        return [_act("close", obj), action]
    if name == "putin" and target is not None and "CLOSED" in target.states:
        return [*_switched_off(target), _act("open", target), action]
    if name in _NEEDS_FACING and not view.faced(obj.id):
        return [_act("turnto", obj), action]
    return None


def _switched_off(node: NodeInfo) -> list[Action]:
    return [_act("switchoff", node)] if "ON" in node.states else []


def _node(view: StateView, arg: str) -> NodeInfo | None:
    ref = parse_arg(arg)
    return view.node(ref.node_id) if ref is not None and ref.node_id is not None else None
