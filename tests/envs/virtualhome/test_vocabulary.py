"""Object names for the parser: canonical ``class (id)``, aliases, and ambiguity."""

from __future__ import annotations

import pytest

from lera_flow.action_schemas.parser import parse_plan
from lera_flow.action_schemas.schema_file import load_action_schema
from lera_flow.envs.virtualhome.vocabulary import name_table


def test_name_table_is_deterministic_and_maps_aliases() -> None:
    names = ("freezer (289)", "fridge (289)", "chair (103)", "chair (106)", "microwave (297)", "microwave")
    table = name_table(names)
    assert table == name_table(names)
    assert table["fridge"] == table["fridge (289)"] == table["freezer"] == ["freezer (289)"]
    assert table["chair"] == ["chair (103)", "chair (106)"]
    assert table["microwave"] == ["microwave (297)"]


def test_the_vocabulary_mapping_resolves_names_to_ids_and_rejects_ambiguity(vh_env) -> None:
    from lera_flow.errors import PlanError

    schema = load_action_schema("virtualhome")
    task = vh_env.reset(1, 0)
    vocabulary = task.info["vocabulary"]
    plan = parse_plan("open('microwave'), [OPEN] <fridge> (289), putin('food_bacon', 'fridge')", schema, vocabulary)
    assert [a.args for a in plan] == [
        ("microwave (297)",), ("freezer (289)",), ("food_bacon (1001)", "freezer (289)"),
    ]
    with pytest.raises(PlanError, match="ambiguous object 'chair'"):
        parse_plan("walk('chair')", schema, vocabulary)


def test_a_chaos_episode_vocabulary_holds_every_object_of_its_scene(vh_env) -> None:
    task = vh_env.reset(5, 0)
    names = {f"{n.class_name} ({n.id})" for n in vh_env.dataset.scene.nodes}
    names |= {f"{n.class_name} ({n.id})" for n in vh_env.episode.changes.add_nodes}
    assert names <= set(task.objects)
    assert "faucet" in task.vocabulary or any(k.startswith("faucet (") for k in task.vocabulary)


def test_name_table_is_linear_in_the_nodes_of_one_class() -> None:
    import time

    from lera_flow.envs.virtualhome.vocabulary import graph_names

    chairs = [("chair", 10 + i) for i in range(30_000)]
    started = time.perf_counter()
    table = name_table(graph_names(chairs))
    elapsed = time.perf_counter() - started
    assert table["chair"] == [f"chair ({10 + i})" for i in range(30_000)]
    assert table["chair (25)"] == ["chair (25)"]
    assert elapsed < 3.0, f"{elapsed:.1f} s for 30k chairs (a quadratic table takes minutes at 100k)"
