"""eai-eval's real material as shipped: its programs parse exactly, its goals and graphs read as they are."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

from lera_flow.action_schemas.parser import parse_plan
from lera_flow.action_schemas.plan import Action, Plan
from lera_flow.action_schemas.schema_file import load_action_schema
from lera_flow.envs.virtualhome import eai_material
from lera_flow.envs.virtualhome.executor import supported_actions
from lera_flow.envs.virtualhome.vocabulary import graph_names, name_table

VH = load_action_schema("virtualhome")
LINES = Path(__file__).parent / "data" / "script_lines.txt"
_VERB = re.compile(r"\[(\w+)\]")
_OBJECT = re.compile(r"<([^<>]+)>\s*\(\s*(?:\d+\.)?(\d+)\s*\)")


def expected_action(line: str) -> Action:
    """The step a script line means, read here independently of the parser."""
    verb = _VERB.match(line.strip())
    assert verb is not None, line
    name = verb.group(1).lower()
    name = VH.action_names.get(name, name)
    return Action(name=name, args=tuple(f"{n} ({i})" for n, i in _OBJECT.findall(line)))


def vocabulary_of(program_id: str) -> dict[str, list[str]]:
    return name_table(graph_names((n["class_name"], n["id"]) for n in eai_material.initial_nodes(program_id)))


def test_the_shipped_material_is_all_there() -> None:
    programs = eai_material.programs()
    goals = eai_material.goal_definitions()
    assert len(programs) == 518
    assert len(goals) == 342
    assert len({g.category for g in goals.values()}) == 26
    assert set(goals) <= set(programs)
    first = programs["1003_2"]
    assert first.title == "Write an email" and first.script[0] == "[RUN] <home_office> (1.319)"


def test_every_shipped_program_parses_as_shipped_into_exactly_its_script() -> None:
    exact = 0
    for program_id, program in eai_material.programs().items():
        plan = parse_plan(program.text, VH, vocabulary_of(program_id))
        assert plan == Plan.of([expected_action(line) for line in program.script]), program_id
        exact += 1
    assert exact == 518


def test_the_corpus_of_real_format_lines_covers_every_simulator_action() -> None:
    lines = [line for line in LINES.read_text(encoding="utf-8").splitlines() if line and not line.startswith("#")]
    verbs = {_VERB.match(line).group(1).lower() for line in lines}  # type: ignore[union-attr]
    assert verbs == set(supported_actions())
    objects = {f"{n} ({i})" for line in lines for n, i in _OBJECT.findall(line)}
    for line in lines:
        assert parse_plan(line, VH, sorted(objects)) == Plan.of([expected_action(line)]), line
    whole = parse_plan(LINES.read_text(encoding="utf-8"), VH, sorted(objects))
    assert len(whole) == len(lines)


def test_initial_graphs_read_as_shipped() -> None:
    for program_id in sorted(eai_material.goal_definitions())[:12]:
        path = eai_material.package_dir() / eai_material.GRAPHS_DIR / f"file{program_id}.json"
        shipped = json.loads(path.read_text(encoding="utf-8"))["init_graph"]
        assert eai_material.initial_graph(program_id) == shipped
        assert eai_material.initial_nodes(program_id) == shipped["nodes"]
        assert "prefab_name" in shipped["nodes"][0] and "bounding_box" in shipped["nodes"][0]


def test_goal_definitions_keep_conditions_and_required_actions() -> None:
    goal = eai_material.goal_definitions()["1003_2"]
    assert goal.category == "Write an email"
    assert goal.conditions == () and goal.actions == ("TYPE", "SWITCHOFF")
    browse = eai_material.goal_definitions()["384_1"]
    assert {"id": 417, "class_name": "computer", "state": "ON"} in browse.conditions
    assert browse.actions == ("LOOKAT|WATCH",)


def test_a_missing_package_is_named_with_the_install_command(monkeypatch: pytest.MonkeyPatch) -> None:
    from lera_flow.errors import SimulationError

    eai_material.package_dir.cache_clear()
    monkeypatch.setattr(eai_material.importlib.util, "find_spec", lambda name: None)
    try:
        with pytest.raises(SimulationError, match="--no-deps"):
            eai_material.package_dir()
    finally:
        eai_material.package_dir.cache_clear()
