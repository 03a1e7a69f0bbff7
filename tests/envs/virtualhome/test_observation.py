"""The text observation: rooms, agent, kitchen containers with states, the task object."""

from __future__ import annotations

from lera_flow.action_schemas.plan import Action


def _episode(vh_env, task_type, kind):
    return next(e for e in vh_env.dataset.episodes if e.task_type == task_type and e.change_kind == kind)


def test_start_of_an_original_episode(vh_env) -> None:
    episode = _episode(vh_env, "heat", None)
    vh_env.reset(episode.episode_id, 0)
    text = vh_env.observe(image=False).text
    assert "Rooms: bathroom (1), bedroom (67), dining_room (201), home_office (319)." in text
    assert "Agent: in bedroom (67); holding nothing" in text
    assert "- microwave (297) in dining_room (201): closed, switched off, plugged in; contains nothing listed" in text
    assert "freezer (289) (the fridge)" in text and "dishwasher (" in text
    assert "- food_bacon (1001): on kitchen_counter (230), in dining_room (201)" in text


def test_the_changed_state_is_visible(vh_env) -> None:
    for kind, words in (("appliance_on", "microwave (297) in dining_room (201): closed, switched on"),
                        ("unplugged", "microwave (297) in dining_room (201): closed, switched off, unplugged")):
        vh_env.reset(_episode(vh_env, "heat", kind).episode_id, 0)
        assert words in vh_env.observe(image=False).text
    episode = _episode(vh_env, "fridge", "inside_closed_container")
    vh_env.reset(episode.episode_id, 0)
    closed = vh_env._view().node(episode.closed_container_id)
    text = vh_env.observe(image=False).text
    assert f"{closed.name} in dining_room (201): closed; contains {episode.changes.add_nodes[0].class_name} (1001)" in text
    assert f"(1001): inside {closed.name}" in text


def test_what_the_agent_holds(vh_env) -> None:
    task = vh_env.reset(1, 0)
    vh_env.execute(task.plan[0])
    vh_env.execute(task.plan[1])
    text = vh_env.observe(image=False).text
    assert "holding food_bacon (1001)" in text
    assert "- food_bacon (1001): held by the agent" in text
    vh_env.execute(Action.of("walk", "microwave (297)"))
    assert "next to microwave (297)" in vh_env.observe(image=False).text
