"""Episode start states: graph changes are applied to a fresh overlay, never to the shared graph."""

from __future__ import annotations


def test_changes_apply_per_state_and_do_not_leak(vh_env) -> None:
    ds = vh_env.dataset
    factory = vh_env._factory
    on = next(e for e in ds.episodes if e.change_kind == "appliance_on" and e.task_type == "heat")
    hidden = next(e for e in ds.episodes if e.change_kind == "inside_closed_container")
    s_on = factory.state(on.changes)
    s_hidden = factory.state(hidden.changes)
    from lera_flow.envs.virtualhome.simulator import simulator

    env = simulator().environment
    assert env.State.ON in s_on.get_node(297).states
    assert env.State.ON not in s_hidden.get_node(297).states
    obj = s_hidden.get_node(1001)
    closed = s_hidden.get_node(hidden.closed_container_id)
    assert s_hidden.has_edge(obj, env.Relation.INSIDE, closed)
    assert env.State.CLOSED in closed.states
    assert factory._graph.get_node(1001) is None  # the shared base graph is untouched
