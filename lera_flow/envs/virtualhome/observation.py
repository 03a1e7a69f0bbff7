"""The text observation of a VirtualHome state: the relevant part of the graph.

Rooms, where the agent is and what it holds, the kitchen containers (and any
container holding the task object) with their states and contents, and where
the task object is. Graph facts only; there is no camera in this simulator.
"""

from __future__ import annotations

from dataclasses import dataclass

from lera_flow.envs.virtualhome.state_view import NodeInfo, StateView

_STATE_WORDS = {
    "OPEN": "open",
    "CLOSED": "closed",
    "ON": "switched on",
    "OFF": "switched off",
    "PLUGGED_IN": "plugged in",
    "PLUGGED_OUT": "unplugged",
}


@dataclass(frozen=True)
class ContainerLine:
    node: NodeInfo
    room: str
    states: tuple[str, ...]
    contents: tuple[str, ...]


def state_words(node: NodeInfo) -> tuple[str, ...]:
    return tuple(_STATE_WORDS[s] for s in _STATE_WORDS if s in node.states)


def relevant_containers(view: StateView, container_ids: list[int], object_id: int) -> list[ContainerLine]:
    ids = list(dict.fromkeys(container_ids + [n.id for n in view.containers_of(object_id)]))
    lines = []
    for node_id in ids:
        node = view.node(node_id)
        if node is None:
            continue
        room = view.room_of(node_id)
        contents = tuple(
            n.name for n in _inside(view, node_id, object_id)
        )
        lines.append(ContainerLine(node, room.name if room else "?", state_words(node), contents))
    return lines


def _inside(view: StateView, container_id: int, object_id: int) -> list[NodeInfo]:
    obj = view.node(object_id)
    if obj is not None and view.has_edge(object_id, "INSIDE", container_id):
        return [obj]
    return []


def object_location(view: StateView, object_id: int) -> str:
    obj = view.node(object_id)
    if obj is None:
        return "unknown"
    if view.is_held(object_id):
        return "held by the agent"
    parts = []
    for container in view.containers_of(object_id):
        parts.append(f"inside {container.name}")
    for support in view.supports_of(object_id):
        parts.append(f"on {support.name}")
    room = view.room_of(object_id)
    where = " and ".join(parts) if parts else "somewhere"
    return f"{where}, in {room.name if room else '?'}"


def observation_text(
    view: StateView, *, object_id: int, container_ids: list[int], names: dict[int, str]
) -> str:
    """The observation shown to models (``names`` gives everyday names, e.g. fridge)."""
    rooms = [n.name for n in view.rooms()]
    agent_room = view.room_of(view.character_id)
    held = view.held()
    near = [n.name for n in view.close_to_agent() if n.id in set(container_ids) | {object_id}]
    lines = [
        "Scene graph of the household (text; no camera image).",
        f"Rooms: {', '.join(rooms)}.",
        f"Agent: in {agent_room.name if agent_room else '?'}; "
        f"holding {', '.join(n.name for n in held) if held else 'nothing'}; "
        f"next to {', '.join(near) if near else 'none of the listed objects'}.",
        "Containers:",
    ]
    for line in relevant_containers(view, container_ids, object_id):
        alias = f' (the {names[line.node.id]})' if line.node.id in names else ""
        contents = ", ".join(line.contents) if line.contents else "nothing listed"
        lines.append(
            f"- {line.node.name}{alias} in {line.room}: {', '.join(line.states) or 'no state'}; "
            f"contains {contents}"
        )
    obj = view.node(object_id)
    if obj is not None:
        lines.append("Task object:")
        lines.append(f"- {obj.name}: {object_location(view, object_id)}")
    return "\n".join(lines)


def task_objects_text(view: StateView, object_ids: list[int]) -> str:
    """The observation for a task on its own graph: rooms, the agent, and each object the
    task names (its states and where it is)."""
    rooms = [n.name for n in view.rooms()]
    agent_room = view.room_of(view.character_id)
    held = view.held()
    posture = sorted(s.lower() for s in view.agent_states() & {"SITTING", "LYING"})
    near = [n.name for n in view.close_to_agent() if n.id in set(object_ids)]
    facing = [n.name for n in view.related(view.character_id, "FACING") if n.id in set(object_ids)]
    lines = [
        "Scene graph of the household (text; no camera image).",
        f"Rooms: {', '.join(rooms)}.",
        f"Agent: in {agent_room.name if agent_room else '?'}; "
        f"holding {', '.join(n.name for n in held) if held else 'nothing'}"
        + (f"; {', '.join(posture)}" if posture else "")
        + f"; next to {', '.join(near) if near else 'none of the listed objects'}"
        + (f"; facing {', '.join(facing)}" if facing else "")
        + ".",
        "Objects of the task:",
    ]
    for node_id in object_ids:
        node = view.node(node_id)
        if node is None or node_id == view.character_id or node.category == "Rooms":
            continue
        states = ", ".join(state_words(node))
        lines.append(f"- {node.name}: {object_location(view, node_id)}" + (f"; {states}" if states else ""))
    return "\n".join(lines)
