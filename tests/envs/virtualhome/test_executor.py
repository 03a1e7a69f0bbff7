"""The wrapper's checks on top of the simulator: ids, names, open appliances, crashes."""

from __future__ import annotations

import pytest

from lera_flow.action_schemas.plan import Action
from lera_flow.envs.virtualhome.executor import CheckedExecutor, names_match


def _heat_episode(vh_env, kind=None):
    return next(
        e for e in vh_env.dataset.episodes if e.task_type == "heat" and e.change_kind == kind
    )


def _walk_and_grab(vh_env, episode):
    vh_env.reset(episode.episode_id, 0)
    obj = f"{vh_env.dataset.episodes[episode.episode_id - 1].changes.add_nodes[0].class_name} (1001)"
    assert vh_env.execute(Action.of("walk", obj)).success
    assert vh_env.execute(Action.of("grab", obj)).success
    return obj


def test_wrong_class_for_an_id_is_a_failed_step(vh_env) -> None:
    vh_env.reset(_heat_episode(vh_env).episode_id, 0)
    assert vh_env.execute(Action.of("walk", "microwave (297)")).success
    out = vh_env.execute(Action.of("open", "fridge (297)"))
    assert not out.success
    assert "297" in out.message and "microwave" in out.message and "fridge" in out.message
    # the microwave stayed closed: the step was not executed on it
    assert "CLOSED" in vh_env._view().node(297).states


def test_name_equivalence_still_allows_the_fridge_alias(vh_env) -> None:
    vh_env.reset(_heat_episode(vh_env).episode_id, 0)
    assert vh_env.execute(Action.of("walk", "fridge (289)")).success
    assert vh_env.execute(Action.of("open", "fridge (289)")).success
    assert "OPEN" in vh_env._view().node(289).states
    assert names_match("fridge", "freezer") and not names_match("fridge", "microwave")


@pytest.mark.parametrize(
    "action",
    [
        Action.of("walk", "microwave (99999)"),
        Action.of("open", "microwave (99999)"),
        Action.of("grab", "food_apple (424242)"),
        Action.of("putin", "food_bacon (1001)", "microwave (99999)"),
        Action.of("switchon", "microwave (-3)"),
    ],
)
def test_unknown_ids_are_failed_steps_with_a_message(vh_env, action) -> None:
    vh_env.reset(_heat_episode(vh_env).episode_id, 0)
    out = vh_env.execute(action)
    assert not out.success
    assert "no object with id" in out.message


def test_switching_on_an_open_microwave_fails(vh_env) -> None:
    vh_env.reset(_heat_episode(vh_env).episode_id, 0)
    assert vh_env.execute(Action.of("walk", "microwave (297)")).success
    assert vh_env.execute(Action.of("open", "microwave (297)")).success
    out = vh_env.execute(Action.of("switchon", "microwave (297)"))
    assert not out.success and "is open" in out.message
    assert "OFF" in vh_env._view().node(297).states
    assert vh_env.execute(Action.of("close", "microwave (297)")).success
    assert vh_env.execute(Action.of("switchon", "microwave (297)")).success


def test_the_raw_simulator_has_the_gaps_the_wrapper_covers(vh_env) -> None:
    """If the simulator ever fixes these, the wrapper's checks can go (the test says so)."""
    from lera_flow.envs.virtualhome.simulator import name_equivalence, simulator

    sim = simulator()
    episode = _heat_episode(vh_env)
    state = vh_env._factory.state(episode.changes)

    def raw(line, state):
        script = sim.scripts.read_script_from_list_string([line])
        return sim.execution.ScriptExecutor(state._graph, name_equivalence()).execute_one_step(script, state)

    ok, state = raw("[WALK] <fridge> (297)", state)  # by id only: walks to the microwave
    assert ok
    ok, state = raw("[OPEN] <fridge> (297)", state)
    assert ok and sim.environment.State.OPEN in state.get_node(297).states
    ok, state = raw("[SWITCHON] <microwave> (297)", state)
    assert ok  # switching on an open microwave is allowed by the simulator
    with pytest.raises(AttributeError):
        raw("[OPEN] <microwave> (99999)", state)


@pytest.mark.parametrize(
    "action, words",
    [
        (Action.of("teleport", "microwave (297)"), "unknown action"),
        (Action.of("open"), "takes 1 object"),
        (Action.of("putin", "microwave (297)"), "takes 2 object"),
        (Action.of("open", "spaceship"), "there is no spaceship"),
        (Action.of("walk", "chair"), "ambiguous"),
        (Action.of("open", "(297)"), "cannot read object"),
    ],
)
def test_malformed_steps_are_failed_steps(vh_env, action, words) -> None:
    vh_env.reset(_heat_episode(vh_env).episode_id, 0)
    out = vh_env.execute(action)
    assert not out.success
    assert words in out.message


def test_a_unique_bare_name_resolves_to_its_node(vh_env) -> None:
    vh_env.reset(_heat_episode(vh_env).episode_id, 0)
    assert vh_env.execute(Action.of("walk", "microwave")).success
    assert vh_env.execute(Action.of("open", "<microwave> (297)")).success


def test_an_exception_inside_the_simulator_becomes_a_failed_step(vh_env, monkeypatch) -> None:
    from lera_flow.envs.virtualhome.simulator import simulator

    def boom(self, script, state, in_place=False):
        raise AttributeError("'NoneType' object has no attribute 'states'")

    monkeypatch.setattr(simulator().execution.ScriptExecutor, "execute_one_step", boom)
    vh_env.reset(_heat_episode(vh_env).episode_id, 0)
    out = CheckedExecutor().step(vh_env._state, Action.of("walk", "microwave (297)"))[0]
    assert not out.success and "could not be executed" in out.message


def test_done_checks_the_goals(vh_env) -> None:
    episode = _heat_episode(vh_env)
    task = vh_env.reset(episode.episode_id, 0)
    assert not vh_env.execute(Action.of("done")).success
    for action in task.plan:
        assert vh_env.execute(action).success
    assert vh_env.execute(Action.of("done")).success


def test_random_steps_never_raise(vh_env) -> None:
    from hypothesis import HealthCheck, given, settings
    from hypothesis import strategies as st

    from lera_flow.envs.virtualhome.executor import supported_actions

    task = vh_env.reset(2, 0)
    names = st.one_of(
        st.sampled_from(task.objects),
        st.builds(lambda c, i: f"{c} ({i})", st.sampled_from(["microwave", "fridge", "plate", "x"]),
                  st.integers(-5, 2000)),
        st.text(max_size=12),
    )
    actions = st.builds(
        lambda name, args: Action(name=name, args=tuple(args)),
        st.sampled_from(supported_actions() + ("done", "fly")),
        st.lists(names, max_size=3),
    )

    @settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
    @given(st.lists(actions, min_size=1, max_size=6))
    def run(steps):
        vh_env.reset(2, 0)
        for action in steps:
            out = vh_env.execute(action)
            assert isinstance(out.success, bool) and (out.success or out.message)

    run()
