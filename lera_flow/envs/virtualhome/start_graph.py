"""Build the simulator's start state for an episode: base scene + graph changes.

``SceneFactory`` turns the dataset's ``SceneGraph`` into one shared
``EnvironmentGraph`` (built once, never mutated) and gives each episode a fresh
``EnvironmentState`` with the episode's ``GraphChanges`` applied as the state's
own overlay. Stepping and checks are ``lera_flow.envs.virtualhome.executor``.
"""

from __future__ import annotations

from typing import Any

from lera_flow.envs.virtualhome.chaos_dataset import GraphChanges, NodeSpec, SceneGraph
from lera_flow.envs.virtualhome.simulator import name_equivalence, simulator


def node_dict(node: NodeSpec, states: tuple[str, ...] | None = None) -> dict[str, Any]:
    return {
        "id": node.id,
        "class_name": node.class_name,
        "category": node.category,
        "properties": list(node.properties),
        "states": list(node.states if states is None else states),
    }


def graph_dict(scene: SceneGraph) -> dict[str, Any]:
    """The simulator's ``{"nodes": [...], "edges": [...]}`` for a scene."""
    return {
        "nodes": [node_dict(n) for n in scene.nodes],
        "edges": [{"from_id": a, "relation_type": r, "to_id": b} for a, r, b in scene.edges],
    }


class SceneFactory:
    """Fresh simulator states for episodes of one base scene."""

    def __init__(self, scene: SceneGraph) -> None:
        self._graph = simulator().environment.EnvironmentGraph(graph_dict(scene))

    def state(self, changes: GraphChanges) -> Any:
        """A new ``EnvironmentState`` (instance selection: script ids are node ids)."""
        return fresh_state(self._graph, changes)


def fresh_state(graph: Any, changes: GraphChanges) -> Any:
    """A new ``EnvironmentState`` over the simulator graph ``graph`` with ``changes`` applied
    as the state's own overlay (the graph itself is never mutated)."""
    env = simulator().environment
    state = env.EnvironmentState(graph, name_equivalence(), instance_selection=True)
    for spec in changes.add_nodes:
        node = env.GraphNode.from_dict(node_dict(spec))
        state._new_nodes[node.id] = node  # keep the dataset's id (add_node renumbers)
    for change in changes.set_states:
        node = state.get_node(change.node).copy()
        node.states = {env.State[s] for s in change.states}
        state.change_node(node)
    for a, rel, b in changes.remove_edges:
        state.delete_edge(state.get_node(a), env.Relation[rel], state.get_node(b))
    for a, rel, b in changes.add_edges:
        state.add_edge(state.get_node(a), env.Relation[rel], state.get_node(b))
    return state
