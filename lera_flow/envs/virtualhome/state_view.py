"""Read-only questions about a simulator state, in plain Python values.

``StateView`` answers what the observation, the schematic, the goal check and
the reference planner need (where an object is, what the agent holds, which
container it is shut in, a node's states) without touching the simulator's
enums elsewhere. It never changes the state.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from lera_flow.envs.virtualhome.chaos_dataset import GoalCondition
from lera_flow.envs.virtualhome.script import canonical_name
from lera_flow.envs.virtualhome.simulator import simulator


@dataclass(frozen=True)
class NodeInfo:
    id: int
    class_name: str
    category: str
    states: frozenset[str]
    properties: frozenset[str]

    @property
    def name(self) -> str:
        return canonical_name(self.class_name, self.id)


class StateView:
    """Questions about one ``EnvironmentState``."""

    def __init__(self, state: Any, character_id: int) -> None:
        self._state = state
        self._env = simulator().environment
        self.character_id = character_id

    def node(self, node_id: int) -> NodeInfo | None:
        node = self._state.get_node(node_id)
        if node is None:
            return None
        return NodeInfo(
            id=node.id,
            class_name=node.class_name,
            category=node.category or "",
            states=frozenset(s.name for s in node.states),
            properties=frozenset(p.name for p in node.properties),
        )

    def related(self, node_id: int, relation: str) -> list[NodeInfo]:
        """Nodes ``x`` with an edge ``node_id relation x``, sorted by id."""
        ids = sorted(self._state.get_node_ids_from(node_id, self._env.Relation[relation]))
        return [n for n in (self.node(i) for i in ids) if n is not None]

    def has_edge(self, a: int, relation: str, b: int) -> bool:
        na, nb = self._state.get_node(a), self._state.get_node(b)
        if na is None or nb is None:
            return False
        return self._state.has_edge(na, self._env.Relation[relation], nb)

    def room_of(self, node_id: int) -> NodeInfo | None:
        for node in self.related(node_id, "INSIDE"):
            if node.category == "Rooms":
                return node
        for node in self.related(node_id, "INSIDE"):
            room = self.room_of(node.id)
            if room is not None:
                return room
        return None

    def rooms(self) -> list[NodeInfo]:
        ids = sorted(n.id for n in self._state.get_nodes() if n.category == "Rooms")
        return [n for n in (self.node(i) for i in ids) if n is not None]

    def held(self) -> list[NodeInfo]:
        return self.related(self.character_id, "HOLDS_RH") + self.related(self.character_id, "HOLDS_LH")

    def is_held(self, node_id: int) -> bool:
        return any(n.id == node_id for n in self.held())

    def containers_of(self, node_id: int) -> list[NodeInfo]:
        """Non-room nodes the object is INSIDE."""
        return [n for n in self.related(node_id, "INSIDE") if n.category != "Rooms"]

    def closed_container_of(self, node_id: int) -> NodeInfo | None:
        """The closed container the object is shut in (what blocks GRAB), if any."""
        for node in self.containers_of(node_id):
            if "CLOSED" in node.states:
                return node
        return None

    def supports_of(self, node_id: int) -> list[NodeInfo]:
        return self.related(node_id, "ON")

    def close_to_agent(self) -> list[NodeInfo]:
        return self.related(self.character_id, "CLOSE")

    def reachable(self, node_id: int) -> bool:
        """The simulator's "close to": next to the node, or next to something that is
        close to it or that it stands on."""
        if self.has_edge(self.character_id, "CLOSE", node_id):
            return True
        for near in self.close_to_agent():
            if self.has_edge(near.id, "CLOSE", node_id) or self.has_edge(node_id, "ON", near.id):
                return True
        return False

    def faced(self, node_id: int) -> bool:
        """The simulator's "facing": the agent faces the node, or something that faces it."""
        if self.has_edge(self.character_id, "FACING", node_id):
            return True
        return any(self.has_edge(n.id, "FACING", node_id) for n in self.related(self.character_id, "FACING"))

    def agent_states(self) -> frozenset[str]:
        node = self.node(self.character_id)
        return node.states if node is not None else frozenset()

    def goal_holds(self, goal: GoalCondition) -> bool:
        if goal.state is not None:
            node = self.node(goal.subject)
            return node is not None and goal.state in node.states
        assert goal.relation is not None and goal.target is not None
        return self.has_edge(goal.subject, goal.relation, goal.target)

    def describe_goal(self, goal: GoalCondition) -> str:
        subject = self.node(goal.subject)
        subject_name = subject.name if subject else str(goal.subject)
        if goal.state is not None:
            return f"{subject_name} is {goal.state}"
        target = self.node(goal.target) if goal.target is not None else None
        target_name = target.name if target else str(goal.target)
        return f"{subject_name} {goal.relation} {target_name}"
