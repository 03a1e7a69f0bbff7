"""A simulator state as the symbolic facts the VirtualHome action schema speaks about.

``graph_facts(state, character_id)`` lists the agent's relations (``close``,
``facing``, ``holding``, ``in_hand``, ``hand_free``, ``sitting``, ...), the
relations between objects (``on``, ``inside``, ``near``, ``faces``,
``in_room``), object states (``open``, ``switched_on``, ``plugged_out``, ...)
and what each object is (``has(x, 'GRABBABLE')``, ``is_a(x, 'cup')``), with
objects named ``class (id)``. It is what ``validate_plan(..., facts=...)``
starts from; it reads the state and never changes it.
"""

from __future__ import annotations

from typing import Any

from lera_flow.action_schemas.predicates import Fact
from lera_flow.envs.virtualhome.script import canonical_name
from lera_flow.envs.virtualhome.simulator import simulator

STATE_PREDICATES = {
    "OPEN": "open",
    "CLOSED": "closed",
    "ON": "switched_on",
    "OFF": "switched_off",
    "PLUGGED_IN": "plugged_in",
    "PLUGGED_OUT": "plugged_out",
    "CLEAN": "clean",
    "DIRTY": "dirty",
}
"""Simulator node states -> the schema's state predicates (other states have none)."""
_OBJECT_RELATIONS = {"ON": "on", "INSIDE": "inside", "CLOSE": "near", "FACING": "faces"}
_HANDS = {"HOLDS_RH": "right", "HOLDS_LH": "left"}


def graph_facts(state: Any, character_id: int) -> frozenset[Fact]:
    """Every fact of the schema's predicate language that holds in ``state``."""
    relation = simulator().environment.Relation
    nodes = {n.id: n for n in state.get_nodes()}
    names = {i: canonical_name(n.class_name, i) for i, n in nodes.items()}
    rooms = {i for i, n in nodes.items() if n.category == "Rooms"}
    facts: set[Fact] = set()
    for node_id, node in nodes.items():
        if node_id == character_id:
            continue
        name = names[node_id]
        facts.update((STATE_PREDICATES[s.name], name) for s in node.states if s.name in STATE_PREDICATES)
        facts.update(("has", name, p.name) for p in node.properties)
        facts.add(("is_a", name, node.class_name))
        if "knife" in node.class_name:
            facts.add(("is_a", name, "knife"))
        room = _room_of(state, node_id, rooms, relation)
        if room is not None:
            facts.add(("in_room", name, names[room]))
        for rel, predicate in _OBJECT_RELATIONS.items():
            for other in state.get_node_ids_from(node_id, relation[rel]):
                if other == character_id:
                    if rel == "ON":
                        facts.add(("wearing", name))
                    continue
                if other in names and not (rel == "INSIDE" and other in rooms):
                    facts.add((predicate, name, names[other]))
    facts |= _agent_facts(state, character_id, names, rooms, relation)
    return frozenset(facts)


def _agent_facts(state: Any, character_id: int, names: dict[int, str], rooms: set[int], relation: Any) -> set[Fact]:
    facts: set[Fact] = set()
    character = state.get_node(character_id)
    if character is None:
        return facts
    states = {s.name for s in character.states}
    facts.update((s.lower(),) for s in ("SITTING", "LYING") if s in states)
    for rel, predicate in (("CLOSE", "close"), ("FACING", "facing"), ("ON", "agent_on")):
        facts.update((predicate, names[i]) for i in state.get_node_ids_from(character_id, relation[rel]) if i in names)
    facts.update(("agent_in", names[i]) for i in state.get_node_ids_from(character_id, relation.INSIDE) if i in rooms)
    for rel, hand in _HANDS.items():
        held = [i for i in state.get_node_ids_from(character_id, relation[rel]) if i in names]
        facts.update(("holding", names[i]) for i in held)
        facts.update(("in_hand", names[i], hand) for i in held)
        if not held:
            facts.add(("hand_free", hand))
    return facts


def _room_of(state: Any, node_id: int, rooms: set[int], relation: Any) -> int | None:
    """The node's room as the simulator finds it: an INSIDE edge to a room, else up the
    chain of INSIDE edges (first container first)."""
    if node_id in rooms:
        return node_id
    seen = {node_id}
    inside = sorted(state.get_node_ids_from(node_id, relation.INSIDE))
    if len(inside) > 1:
        return next((i for i in inside if i in rooms), None)
    while inside:
        current = inside[0]
        if current in rooms:
            return current
        if current in seen:
            return None
        seen.add(current)
        inside = sorted(state.get_node_ids_from(current, relation.INSIDE))
    return None
