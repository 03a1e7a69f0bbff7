"""ChaOS changes of a task's start graph: which are proposed, and which make valid variants."""

from __future__ import annotations

from pathlib import Path

import pytest

from lera_flow.envs.virtualhome.chaos_dataset import GraphChanges, StateChange
from lera_flow.envs.virtualhome.datagen.changes import candidates, check_variant
from lera_flow.envs.virtualhome.env_graph_tasks import GraphTasksEnv
from lera_flow.envs.virtualhome.options import VirtualHomeOptions
from lera_flow.envs.virtualhome.task_file import FileSource

EXAMPLE = Path(__file__).resolve().parents[3] / "docs" / "examples" / "virtualhome_tasks.yaml"


@pytest.fixture(scope="module")
def env() -> GraphTasksEnv:
    source = FileSource(str(EXAMPLE))
    return GraphTasksEnv(VirtualHomeOptions(dataset=str(EXAMPLE)), source=source)


def _candidates(env: GraphTasksEnv, task_id: int, kind: str):  # type: ignore[no-untyped-def]
    spec = env.spec(task_id)
    return candidates(kind, env.source.graph(spec.graph), env.reset(task_id, 0).plan)  # type: ignore[arg-type]


@pytest.mark.parametrize(
    "kind,subject,fragment",
    [
        ("unplugged", 13, "microwave (13) is unplugged"),
        ("switched_on", 13, "microwave (13) is switched on"),
        ("inside_closed_container", 12, "food_apple (12) is inside the closed"),
    ],
)
def test_a_proposed_change_is_a_valid_variant(env: GraphTasksEnv, kind: str, subject: int, fragment: str) -> None:
    found = _candidates(env, 2, kind)
    assert found and found[0].subject == subject and fragment in found[0].description
    failure = check_variant(env, 2, found[0].changes)
    assert failure is not None
    script_step = {"unplugged": "[SWITCHON]", "switched_on": "[OPEN]", "inside_closed_container": "[GRAB]"}[kind]
    assert failure.action.startswith(script_step)


def test_changes_that_do_not_apply_are_not_proposed(env: GraphTasksEnv) -> None:
    assert _candidates(env, 1, "unplugged") == []  # task 1 switches nothing on
    assert _candidates(env, 1, "closed") == []  # nothing the plan uses starts open
    assert _candidates(env, 1, "moved") == []  # one room: nowhere else to move the apple


def test_a_change_the_plan_survives_is_not_a_variant(env: GraphTasksEnv) -> None:
    assert check_variant(env, 1, GraphChanges()) is None
    unplugged_fridge = GraphChanges(set_states=(StateChange(node=10, states=("CLOSED", "PLUGGED_OUT")),))
    assert check_variant(env, 1, unplugged_fridge) is None  # putting the apple in needs no power
