"""Users' own task files: VirtualHome graphs as VirtualHome writes them, plans, goals, located errors."""

from __future__ import annotations

import json
import re
import textwrap
from pathlib import Path

import pytest
import yaml

from lera_flow.envs import make_env
from lera_flow.envs.virtualhome import eai_material
from lera_flow.envs.virtualhome.task_file import FileSource
from lera_flow.errors import TaskFileError, UsageError

EXAMPLE = Path(__file__).resolve().parents[3] / "docs" / "examples" / "virtualhome_tasks.yaml"


def _oracle(env, task_id: int) -> bool:  # type: ignore[no-untyped-def]
    task = env.reset(task_id, 0)
    steps = [env.execute(a) for a in task.plan]
    return all(s.success for s in steps) and all(g.satisfied for g in env.goal_status())


def test_the_documented_example_runs() -> None:
    env = make_env("virtualhome", {"dataset": str(EXAMPLE)})
    assert [t.task_id for t in env.tasks()] == [1, 2]
    assert [t.family for t in env.tasks()] == ["fridge", "heat"]
    assert all(_oracle(env, t.task_id) for t in env.tasks())
    assert env.tasks()[1].goals == ("food_apple (12) INSIDE microwave (13)", "microwave (13) is ON", "executed SWITCHON")


@pytest.mark.parametrize("wrapped", [True, False])
def test_a_real_graph_file_as_virtualhome_writes_it(tmp_path: Path, wrapped: bool) -> None:
    program = eai_material.programs()["1004_2"]
    graph = eai_material.initial_graph("1004_2")
    assert "prefab_name" in graph["nodes"][0]
    (tmp_path / "scene.json").write_text(json.dumps({"init_graph": graph, "final_graph": graph} if wrapped else graph))
    tasks = {"tasks": [{"instruction": program.title, "graph_file": "scene.json", "plan": list(program.script),
                        "goals": [{"from_id": 1000, "relation_type": "INSIDE", "to_id": 289}]}]}
    path = tmp_path / "mine.json"
    path.write_text(json.dumps(tasks))
    env = make_env("virtualhome", {"dataset": str(path)})
    task = env.tasks()[0]
    assert f"freezer (289)" in task.objects and len(task.plan) == len(program.script)
    assert _oracle(env, 1)


def _write(tmp_path: Path, text: str, name: str = "tasks.yaml") -> Path:
    path = tmp_path / name
    path.write_text(textwrap.dedent(text))
    return path


def _example_with(tmp_path: Path, edit) -> Path:  # type: ignore[no-untyped-def]
    data = yaml.safe_load(EXAMPLE.read_text())
    edit(data["tasks"][0])
    path = tmp_path / "tasks.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def _line_of(path: Path, needle: str) -> int:
    return next(i for i, line in enumerate(path.read_text().splitlines(), 1) if needle in line)


@pytest.mark.parametrize(
    "edit,needle,fragment",
    [
        (lambda t: t["graph"]["edges"][0].update(relation_type="INSDE"), "INSDE", "unknown relation 'INSDE'; did you mean 'INSIDE'?"),
        (lambda t: t["graph"]["edges"][1].update(to_id=99), "to_id: 99", "edge to_id 99 is not a node of the graph"),
        (lambda t: t["graph"]["nodes"][2]["states"].append("OPENED"), "OPENED", "unknown state 'OPENED'"),
        (lambda t: t["plan"].__setitem__(1, "[GRAB] <food_apple> (14)"), "(14)", "no object has the id 14"),
        (lambda t: t["plan"].__setitem__(1, "pause"), "pause", "'pause' is not an action"),
        (lambda t: t["goals"].append({"id": 77, "state": "OPEN"}), "id: 77", "goal names node 77"),
        (lambda t: t["goals"].append({"action": "FLY"}), "FLY", "unknown action 'FLY'"),
        (lambda t: t.pop("instruction"), "- id: 1", "instruction"),
        (lambda t: t.update(graph_file="scene.json"), "- id: 1", "one of them"),
    ],
)
def test_errors_name_the_place_in_the_file(tmp_path: Path, edit, needle: str, fragment: str) -> None:  # type: ignore[no-untyped-def]
    path = _example_with(tmp_path, edit)
    with pytest.raises(TaskFileError) as info:
        FileSource(str(path))
    message = str(info.value)
    assert fragment in message
    location = info.value.location
    assert location is not None and location.line is not None
    assert abs(location.line - _line_of(path, needle)) <= 3, (message, _line_of(path, needle))


def test_json_files_get_positions_too(tmp_path: Path) -> None:
    path = _write(tmp_path, '{"tasks": [\n  {"instruction": "x",\n   "plan": 7}\n]}', "bad.json")
    with pytest.raises(TaskFileError) as info:
        FileSource(str(path))
    assert re.match(r".*bad\.json:\d+:\d+: ", str(info.value))
    broken = _write(tmp_path, '{"tasks": [\n  {"instruction": "x",,}\n]}', "broken.json")
    with pytest.raises(TaskFileError, match=r"broken\.json:2:\d+: JSON syntax error"):
        FileSource(str(broken))


def test_a_missing_graph_file_is_named_at_the_task(tmp_path: Path) -> None:
    path = _example_with(tmp_path, lambda t: (t.pop("graph"), t.update(graph_file="nowhere.json")))
    with pytest.raises(TaskFileError, match="graph_file 'nowhere.json': file not found"):
        FileSource(str(path))


def test_yaml_on_and_off_are_the_simulator_states(tmp_path: Path) -> None:
    text = EXAMPLE.read_text().replace('state: "ON"', "state: ON").replace('relation_type: "ON"', "relation_type: ON")
    assert "state: ON" in text
    path = _write(tmp_path, text)
    env = make_env("virtualhome", {"dataset": str(path)})
    assert _oracle(env, 2)


def test_a_task_file_and_a_suite_are_one_or_the_other() -> None:
    with pytest.raises(UsageError, match="either suite"):
        make_env("virtualhome", {"dataset": str(EXAMPLE), "suite": "eai"})


def _graph_of(nodes: int) -> dict:
    return {"nodes": [{"id": 1, "class_name": "kitchen"}, {"id": 2, "class_name": "character"}]
            + [{"id": 10 + i, "class_name": "chair"} for i in range(nodes - 2)],
            "edges": [{"from_id": 2, "relation_type": "INSIDE", "to_id": 1}]}


def _one_task(**scene) -> dict:  # type: ignore[no-untyped-def]
    return {"tasks": [{"instruction": "Walk to a chair.", **scene, "plan": ["[WALK] <chair> (10)"],
                       "goals": [{"from_id": 2, "relation_type": "CLOSE", "to_id": 10}]}]}


@pytest.mark.parametrize("where", ["inline", "graph_file"])
def test_a_graph_over_the_node_limit_is_refused_before_it_is_read(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, where: str
) -> None:
    from lera_flow.envs.virtualhome import task_file

    monkeypatch.setattr(task_file, "MAX_GRAPH_NODES", 50)
    if where == "inline":
        path = tmp_path / "tasks.yaml"
        path.write_text(yaml.safe_dump(_one_task(graph=_graph_of(51))))
    else:
        (tmp_path / "scene.json").write_text(json.dumps(_graph_of(51)))
        path = tmp_path / "tasks.json"
        path.write_text(json.dumps(_one_task(graph_file="scene.json")))
    with pytest.raises(TaskFileError, match="the graph has 51 nodes; the limit is 50"):
        FileSource(str(path))
    (tmp_path / "scene.json").write_text(json.dumps(_graph_of(50)))
    path.write_text(json.dumps(_one_task(graph_file="scene.json")))
    assert len(FileSource(str(path)).nodes("0")) == 50


def test_a_graph_of_many_nodes_of_one_class_loads_in_seconds(tmp_path: Path) -> None:
    import time

    path = tmp_path / "chairs.json"
    path.write_text(json.dumps(_one_task(graph=_graph_of(20_000))))
    FileSource(str(path))  # warm: the simulator's names and the action schema
    started = time.perf_counter()
    source = FileSource(str(path))
    elapsed = time.perf_counter() - started
    assert len(source.nodes("0")) == 20_000
    assert elapsed < 20.0, f"{elapsed:.1f} s for 20k chairs (the quadratic name table took about 40 s)"


def test_contradictory_states_of_a_node_are_a_located_error(tmp_path: Path) -> None:
    path = _write(tmp_path, EXAMPLE.read_text().replace("states: [CLOSED, OFF, PLUGGED_IN]",
                                                        "states: [CLOSED, OFF, PLUGGED_IN, \"ON\"]"))
    with pytest.raises(TaskFileError) as info:
        FileSource(str(path))
    assert "node 13 (microwave) is both OFF and ON" in str(info.value)
    assert info.value.location is not None and info.value.location.line == _line_of(path, "class_name: microwave")


def test_a_duplicate_json_key_is_located_even_in_a_file_too_big_to_re_read(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    from lera_flow.envs.virtualhome import task_file

    path = _write(tmp_path, '{"version": 1,\n "tasks": [],\n "tasks": []}\n', "dup.json")
    with pytest.raises(TaskFileError, match=r"dup\.json:3:2: duplicate key 'tasks' \(first defined at line 2\)"):
        FileSource(str(path))
    monkeypatch.setattr(task_file, "MAX_POSITIONED_JSON_CHARS", 10)
    with pytest.raises(TaskFileError, match=r"dup\.json: duplicate key 'tasks'"):
        FileSource(str(path))


def test_a_yaml_task_file_over_its_size_limit_is_refused_before_it_is_parsed(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    from lera_flow.envs.virtualhome import task_file

    monkeypatch.setattr(task_file, "MAX_YAML_BYTES", 1024)
    path = tmp_path / "tasks.yaml"
    path.write_text(yaml.safe_dump(_one_task(graph=_graph_of(60))))
    with pytest.raises(TaskFileError, match=r"tasks\.yaml: file is .*; the limit is 1\.0 kB for YAML; give a large "
                                            r"scene as a JSON graph_file"):
        FileSource(str(path))
    path = tmp_path / "tasks.json"  # the same size as JSON is read
    path.write_text(json.dumps(_one_task(graph=_graph_of(60))))
    assert len(FileSource(str(path)).nodes("0")) == 60
