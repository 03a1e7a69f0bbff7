"""``docs/architecture.md`` against the code: the floors table is the import graph's.

The graph is computed with ``ast`` from every ``import`` in ``lera_flow/`` (lazy ones
inside functions too). Its rooms are the top-level packages (``cache/``) and modules
(``cli.py``, ``__init__.py``); a room's floor is one above the highest room it imports.
A new module inside a package changes nothing here unless it adds an import between rooms.
"""

from __future__ import annotations

import ast
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
PACKAGE = ROOT / "lera_flow"
ARCHITECTURE = ROOT / "docs" / "architecture.md"


def room_of_module(dotted: str) -> str | None:
    """The room a dotted ``lera_flow...`` name is in; None outside lera_flow."""
    parts = dotted.split(".")
    if parts[0] != "lera_flow":
        return None
    if len(parts) == 1:
        return "__init__.py"
    if (PACKAGE / parts[1]).is_dir():
        return parts[1] + "/"
    if (PACKAGE / f"{parts[1]}.py").is_file():
        return parts[1] + ".py"
    return "__init__.py"  # a name defined in lera_flow/__init__.py


def room_of_file(path: Path) -> str:
    rel = path.relative_to(PACKAGE).parts
    return rel[0] + "/" if len(rel) > 1 else rel[0]


def imported_rooms(path: Path) -> set[str]:
    """Every room ``path`` imports from (names, not files: ``from lera_flow import errors`` is ``errors.py``)."""
    package = ".".join(("lera_flow",) + path.relative_to(PACKAGE).parts[:-1])
    found: set[str | None] = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            found.update(room_of_module(alias.name) for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[: len(package.split(".")) - node.level + 1]
                module = ".".join(base + ([node.module] if node.module else []))
            else:
                module = node.module or ""
            if module == "lera_flow":
                found.update(room_of_module(f"lera_flow.{alias.name}") for alias in node.names)
            else:
                found.add(room_of_module(module))
    return {room for room in found if room is not None}


def import_graph() -> dict[str, set[str]]:
    """Room -> the other rooms it imports."""
    graph: dict[str, set[str]] = {}
    for path in sorted(PACKAGE.rglob("*.py")):
        room = room_of_file(path)
        graph.setdefault(room, set()).update(imported_rooms(path) - {room})
    return graph


def circles(graph: dict[str, set[str]]) -> list[list[str]]:
    """Each import circle found by a depth-first walk, as the rooms along it."""
    found, state, stack = [], {}, []

    def visit(room: str) -> None:
        state[room] = "open"
        stack.append(room)
        for target in sorted(graph.get(room, ())):
            if state.get(target) == "open":
                found.append(stack[stack.index(target):] + [target])
            elif target not in state:
                visit(target)
        stack.pop()
        state[room] = "done"

    for room in sorted(graph):
        if room not in state:
            visit(room)
    return found


def floors(graph: dict[str, set[str]]) -> dict[str, int]:
    out: dict[str, int] = {}

    def floor(room: str) -> int:
        if room not in out:
            out[room] = 1 + max((floor(t) for t in graph.get(room, ())), default=0)
        return out[room]

    for room in graph:
        floor(room)
    return out


def documented_floors() -> dict[str, int]:
    """The floors table of docs/architecture.md: each backticked room in a row -> that row's floor."""
    out: dict[str, int] = {}
    for line in ARCHITECTURE.read_text(encoding="utf-8").splitlines():
        row = re.match(r"^\|\s*(\d+)\s*\|([^|]*)\|", line)
        if row:
            for room in re.findall(r"`([^`]+)`", row[2]):
                assert room not in out, f"{room} is listed on two floors"
                out[room] = int(row[1])
    return out


def test_the_import_graph_has_no_circle() -> None:
    assert circles(import_graph()) == []


def test_the_floors_table_lists_every_room_on_its_computed_floor() -> None:
    computed = floors(import_graph())
    documented = documented_floors()
    assert sorted(set(computed) - set(documented)) == [], "rooms missing from the floors table"
    assert sorted(set(documented) - set(computed)) == [], "the floors table lists rooms that do not exist"
    wrong = {room: (documented[room], computed[room]) for room in computed if documented[room] != computed[room]}
    assert wrong == {}, "room: (documented floor, computed floor)"


def test_no_import_runs_up_a_documented_floor() -> None:
    documented = documented_floors()
    upward = [(room, target) for room, targets in import_graph().items() for target in targets
              if documented.get(target, 0) >= documented.get(room, 0)]
    assert upward == []


def test_the_graph_sees_lazy_and_package_imports() -> None:
    """The walk counts the imports this test relies on seeing (one of each kind)."""
    rooms = imported_rooms(PACKAGE / "cli.py")
    assert "errors.py" in rooms  # imported at the top
    assert "__init__.py" in rooms  # ``from lera_flow import __version__`` inside a function
    assert room_of_module("lera_flow") == "__init__.py"
    assert room_of_module("lera_flow.__version__") == "__init__.py"
    assert room_of_module("lera_flow.envs.remote.server") == "envs/"
    assert room_of_module("httpx") is None
    assert circles({"a": {"b"}, "b": {"a"}}) == [["a", "b", "a"]]
    assert floors({"a": {"b"}, "b": set(), "c": {"a", "b"}}) == {"a": 2, "b": 1, "c": 3}


def from_model_flags() -> list[str]:
    """The flags ``cli.py`` declares through ``from_model`` (their default is a model field's)."""
    tree = ast.parse((PACKAGE / "cli.py").read_text(encoding="utf-8"))
    return sorted(
        call.args[0].args[0].value
        for call in ast.walk(tree)
        if isinstance(call, ast.Call) and getattr(call.func, "id", None) == "from_model"
        and isinstance(call.args[0], ast.Call) and isinstance(call.args[0].args[0], ast.Constant)
    )


def test_the_flags_said_to_keep_one_default_are_those_from_model_declares() -> None:
    text = ARCHITECTURE.read_text(encoding="utf-8")
    claim = text[text.index("through `cli.from_model`"):text.index("Every other flag")]
    assert sorted(re.findall(r"`(--[a-z-]+)`", claim)) == from_model_flags()
