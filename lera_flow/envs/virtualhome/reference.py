"""The privileged reference replanner's plan: a correct script from the TRUE state.

``reference_actions`` looks at the real graph (where the object is, whether it
is shut in a closed container, whether the goal appliance is open, on or
unplugged) and writes the remaining steps that reach the episode's goals, e.g.
SWITCHOFF before OPEN, PLUGIN before SWITCHON, OPEN the cupboard before GRAB.
It is shown only to the ``reference`` provider, never to a real model.
"""

from __future__ import annotations

from lera_flow.envs.virtualhome.state_view import NodeInfo, StateView
from lera_flow.schemas.plan import Action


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
