"""The real material eai-eval ships for TrimmedTestScene1, read as it is shipped.

``programs()`` lists the 518 programs (title, description, script lines with
VirtualHome's ``(1.201)`` ids); ``goal_definitions()`` the 342 tasks of
``task_state_LTL_formula_accurate.json`` with their category and ``vh_goal``
(states, relations and required actions); ``initial_graph(program_id)`` a
program's initial scene graph as a dict, exactly as shipped. Nothing here
imports the simulator, so ``lera-flow tasks`` can list the suite quickly.
"""

from __future__ import annotations

import ast
import importlib.util
import json
from functools import lru_cache
from pathlib import Path
from typing import Any

from pydantic import BaseModel, ConfigDict

from lera_flow.envs.virtualhome.simulator import INSTALL_COMMAND
from lera_flow.errors import SimulationError

SCENE_DIR = "TrimmedTestScene1_graph/results_intentions_march-13-18"
PROGRAMS_DIR = f"dataset/programs_processed_precond_nograb_morepreconds/executable_programs/{SCENE_DIR}"
GRAPHS_DIR = f"dataset/programs_processed_precond_nograb_morepreconds/init_and_final_graphs/{SCENE_DIR}"
GOALS_FILE = "resources/task_state_LTL_formula_accurate.json"


class Program(BaseModel):
    """One shipped program file: ``file<program_id>.txt``."""

    model_config = ConfigDict(frozen=True)

    program_id: str
    title: str
    description: str
    script: tuple[str, ...]
    """The script lines as shipped, e.g. ``[WALK] <dining_room> (1.201)``."""
    text: str
    """The whole file."""


class GoalDefinition(BaseModel):
    """One task's goal: its category and ``vh_goal`` (``goal`` conditions, required ``actions``)."""

    model_config = ConfigDict(frozen=True)

    program_id: str
    category: str
    conditions: tuple[dict[str, Any], ...]
    actions: tuple[str, ...]
    """Each entry is one required action, alternatives joined by ``|`` (``LOOKAT|WATCH``)."""


@lru_cache(maxsize=1)
def package_dir() -> Path:
    """Where eai-eval is installed (found without importing its simulator)."""
    spec = importlib.util.find_spec("virtualhome_eval")
    if spec is None or not spec.submodule_search_locations:
        raise SimulationError(f"the EAI suite reads the data of the 'eai-eval' package; install it with: {INSTALL_COMMAND}")
    return Path(list(spec.submodule_search_locations)[0])


def read_program(path: Path) -> Program:
    """A program file: title line, description line, then ``[ACTION] <obj> (1.id)`` lines."""
    text = path.read_text(encoding="utf-8")
    lines = text.splitlines()
    script = tuple(line.strip() for line in lines if line.strip().startswith("["))
    return Program(
        program_id=path.stem.removeprefix("file"),
        title=lines[0].strip() if lines else "",
        description=lines[1].strip() if len(lines) > 1 else "",
        script=script,
        text=text,
    )


@lru_cache(maxsize=1)
def programs() -> dict[str, Program]:
    """Every shipped program of TrimmedTestScene1, by program id (``"1003_2"``)."""
    folder = package_dir() / PROGRAMS_DIR
    files = sorted(folder.glob("file*.txt"))
    if not files:
        raise SimulationError(f"no programs under {folder}; is eai-eval 1.0.5 installed? ({INSTALL_COMMAND})")
    return {p.program_id: p for p in map(read_program, files)}


@lru_cache(maxsize=1)
def goal_definitions() -> dict[str, GoalDefinition]:
    """The goal of every task eai-eval defines, by program id, in file order."""
    path = package_dir() / GOALS_FILE
    with open(path, encoding="utf-8") as fh:
        data = json.load(fh)["scene_1"]
    out: dict[str, GoalDefinition] = {}
    for category, tasks in data.items():
        if isinstance(tasks, str):  # some categories are stored as a Python repr of the dict
            tasks = ast.literal_eval(tasks)
        for program_id, task in tasks.items():
            goal = task["vh_goal"]
            out[program_id] = GoalDefinition(
                program_id=program_id,
                category=category,
                conditions=tuple(goal["goal"]),
                actions=tuple(goal["actions"]),
            )
    return out


def _graph_text(program_id: str) -> str:
    path = package_dir() / GRAPHS_DIR / f"file{program_id}.json"
    try:
        return path.read_text(encoding="utf-8")
    except OSError as exc:
        raise SimulationError(f"cannot read the initial graph of program {program_id}: {exc}") from None


@lru_cache(maxsize=8)
def initial_graph(program_id: str) -> dict[str, Any]:
    """The program's initial graph (``nodes``/``edges``, with ``prefab_name`` etc.), as shipped.

    Only the ``init_graph`` value is decoded (the file also holds the final graph).
    Cached: callers must not change it."""
    text = _graph_text(program_id)
    graph = _value_after(text, '"init_graph"', "{")
    if isinstance(graph, dict) and "nodes" in graph and "edges" in graph:
        return graph
    return json.loads(text)["init_graph"]


def _value_after(text: str, key: str, opener: str, start: int = 0) -> Any:
    """The JSON value written right after ``key:`` (the first ``key`` from ``start``), decoded
    alone from its ``opener``; None when the text is not laid out so or does not decode."""
    at = text.find(key, start)
    bracket = text.find(opener, at) if at >= 0 else -1
    if bracket < 0 or text[at + len(key) : bracket].strip() != ":":
        return None
    try:
        return json.JSONDecoder().raw_decode(text, bracket)[0]
    except ValueError:
        return None


def initial_nodes(program_id: str) -> list[dict[str, Any]]:
    """The nodes of the program's initial graph, read without decoding its thousands of edges
    (the shipped files list ``init_graph`` nodes first; anything else falls back to a full read)."""
    path = package_dir() / GRAPHS_DIR / f"file{program_id}.json"
    head = ""
    try:
        with open(path, encoding="utf-8") as fh:
            while '"edges"' not in head:
                chunk = fh.read(1 << 17)
                if not chunk:
                    break
                head += chunk
    except OSError as exc:
        raise SimulationError(f"cannot read the initial graph of program {program_id}: {exc}") from None
    start = head.find('"init_graph"')
    nodes = _value_after(head, '"nodes"', "[", start) if start >= 0 else None
    if isinstance(nodes, list):
        return nodes
    return list(initial_graph(program_id)["nodes"])
