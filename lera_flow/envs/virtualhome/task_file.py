"""Users' own VirtualHome tasks: the task file format, read with located errors.

A task file (YAML, or JSON) holds ``tasks``, each with an ``instruction``, a
``graph`` exactly as VirtualHome writes it (``nodes`` with ``id``,
``class_name``, ``category``, ``properties``, ``states`` and any other fields
such as ``prefab_name`` or ``bounding_box``; ``edges`` with ``from_id``,
``relation_type``, ``to_id``) or a ``graph_file`` holding one, a ``plan``
(script lines or any plan text the parser reads) and ``goals`` in eai-eval's
``vh_goal`` form. ``FileSource`` checks it (names, ids, the plan against the
graph, states that contradict, sizes) and serves it to ``GraphTasksEnv``; every
error, a YAML or JSON mistake included, is a ``TaskFileError`` at file:line:column.
The format is documented in docs/virtualhome.md.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from lera_flow.envs.virtualhome.goals import SimulatorName, TaskGoal
from lera_flow.envs.virtualhome.graph_tasks import GraphTask
from lera_flow.envs.virtualhome.vocabulary import graph_names, name_table
from lera_flow.errors import PlanError, SourceLocation, TaskFileError
from lera_flow.located_validation import located_error
from lera_flow.lookup import closest
from lera_flow.yaml_source import (
    DATA_LIMITS,
    DataPath,
    YamlSource,
    display_path,
    parse_yaml_source,
    read_config_text,
)


class GraphNode(BaseModel):
    """A node as VirtualHome writes it; fields beyond these are allowed and ignored."""

    model_config = ConfigDict(extra="allow")

    id: int
    class_name: str = Field(min_length=1)
    category: str | None = None
    properties: list[str] = []
    states: list[SimulatorName] = []


class GraphEdge(BaseModel):
    model_config = ConfigDict(extra="allow")

    from_id: int
    relation_type: SimulatorName
    to_id: int


class SceneGraph(BaseModel):
    """``{"nodes": [...], "edges": [...]}``, VirtualHome's graph format."""

    model_config = ConfigDict(extra="allow")

    nodes: list[GraphNode] = Field(min_length=1)
    edges: list[GraphEdge] = []


class TaskEntry(BaseModel):
    """One task of the file."""

    model_config = ConfigDict(extra="forbid")

    id: int | None = Field(None, ge=1, description="task id (default: its position, from 1)")
    family: str = Field("tasks", description="group for per-task tables")
    instruction: str = Field(min_length=1)
    graph: SceneGraph | None = None
    graph_file: str | None = Field(None, description="a JSON graph file, relative to the task file")
    plan: str | list[str] = Field(description="script lines, e.g. '[WALK] <kitchen> (205)', or any plan text")
    goals: list[TaskGoal] = Field(min_length=1)

    @model_validator(mode="after")
    def _one_graph(self) -> "TaskEntry":
        if (self.graph is None) == (self.graph_file is None):
            raise ValueError("give the task's scene as graph: {nodes, edges} or as graph_file: PATH (one of them)")
        return self

    @property
    def plan_text(self) -> str:
        return self.plan if isinstance(self.plan, str) else "\n".join(self.plan)


class TaskFile(BaseModel):
    model_config = ConfigDict(extra="forbid")

    version: Literal[1] = 1
    tasks: list[TaskEntry] = Field(min_length=1)


MAX_GRAPH_NODES = 100_000
"""Most nodes one scene graph may have (VirtualHome's scenes have a few hundred)."""
MAX_GRAPH_EDGES = 1_000_000
"""Most edges one scene graph may have (VirtualHome's scenes have a few thousand)."""
MAX_YAML_BYTES = 16_000_000
"""Largest YAML task file (YAML reads some 50 times slower than JSON: a 100 MB one took minutes)."""
MAX_POSITIONED_JSON_CHARS = 16 * 1024 * 1024
"""Largest JSON file re-read for line numbers when it is wrong (a bigger one is named, not located)."""


class _DuplicateKey(Exception):
    """Internal: a JSON object names a key twice (located afterwards, from the YAML view)."""


def _refuse_duplicates(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
    result: dict[str, Any] = {}
    for key, value in pairs:
        if key in result:
            raise _DuplicateKey(key)
        result[key] = value
    return result


class _Document:
    """A file's data and where each value sits. YAML is read with positions; JSON is read by
    ``json`` and, only for an error, again as YAML for the positions (its tabs as spaces, one
    for one, so lines and columns stay the same)."""

    def __init__(self, path: Path) -> None:
        self.path = path
        self.shown = display_path(path)
        is_json = path.suffix.lower() == ".json"
        try:
            self.text = read_config_text(path, error=TaskFileError,
                                         max_bytes=DATA_LIMITS.max_bytes if is_json else MAX_YAML_BYTES)
        except TaskFileError as exc:
            if is_json or "limit" not in exc.problem:
                raise
            raise TaskFileError(f"{exc.problem} for YAML; give a large scene as a JSON graph_file "
                                "(read up to the data limit, much faster)", location=exc.location) from None
        self._source: YamlSource | None = None
        if is_json:
            self.data = self._json()
        else:  # every YAML mistake is a located TaskFileError from here
            self._source = parse_yaml_source(self.text, self.shown, error=TaskFileError, limits=DATA_LIMITS)
            self.data = self._source.data

    def _json(self) -> Any:
        try:
            return json.loads(self.text, object_pairs_hook=_refuse_duplicates)
        except json.JSONDecodeError as exc:
            raise TaskFileError(f"JSON syntax error: {exc.msg}",
                                location=SourceLocation(self.shown, exc.lineno, exc.colno)) from None
        except RecursionError:
            raise TaskFileError("nested too deeply", location=SourceLocation(self.shown)) from None
        except _DuplicateKey as exc:
            if len(self.text) <= MAX_POSITIONED_JSON_CHARS:
                self._positions()  # raises the located "duplicate key" error
            raise TaskFileError(f"duplicate key {exc.args[0]!r}", location=SourceLocation(self.shown),
                                expected="each key once per object") from None

    def _positions(self) -> YamlSource:
        """The YAML view of a JSON file (JSON allows tabs only as whitespace, never inside strings)."""
        return parse_yaml_source(self.text.replace("\t", " "), self.shown, error=TaskFileError, limits=DATA_LIMITS)

    @property
    def source(self) -> YamlSource:
        if self._source is None:
            self._source = YamlSource(path=self.shown, data=self.data)  # without positions: the file's own place
            if len(self.text) <= MAX_POSITIONED_JSON_CHARS:
                try:
                    self._source = self._positions()
                except TaskFileError:
                    pass
        return self._source

    def location(self, where: DataPath) -> SourceLocation:
        return self.source.location(where)

    def validate(self, model: type[BaseModel]) -> Any:
        if not isinstance(self.data, dict):
            raise TaskFileError("the file must be a mapping", location=self.location(()),
                                got=type(self.data).__name__, expected=f"a {model.__name__} mapping")
        try:
            return model.model_validate(self.data)
        except ValidationError as exc:
            raise located_error(self.source, model, exc, TaskFileError) from None

    def check_graph_size(self, graph: Any, where: DataPath) -> None:
        """Refuse a graph over ``MAX_GRAPH_NODES`` nodes or ``MAX_GRAPH_EDGES`` edges before it is read."""
        if not isinstance(graph, dict):
            return
        for field, limit in (("nodes", MAX_GRAPH_NODES), ("edges", MAX_GRAPH_EDGES)):
            items = graph.get(field)
            if isinstance(items, list) and len(items) > limit:
                where_known = self._source is not None  # a JSON file is not re-read for a position here
                raise TaskFileError(f"the graph has {len(items):,} {field}; the limit is {limit:,}",
                                    location=self.location(where + (field,)) if where_known
                                    else SourceLocation(self.shown))


class FileSource:
    """A task file as a ``TaskSource`` (checked when it is opened)."""

    def __init__(self, path: str) -> None:
        if not path:
            raise TaskFileError("no task file given (dataset=PATH)")
        self.path = Path(path)
        self.label = display_path(self.path)
        self._document = _Document(self.path)
        tasks = self._document.data.get("tasks") if isinstance(self._document.data, dict) else None
        for index, task in enumerate(tasks if isinstance(tasks, list) else ()):
            if isinstance(task, dict):
                self._document.check_graph_size(task.get("graph"), ("tasks", index, "graph"))
        self._file: TaskFile = self._document.validate(TaskFile)
        self._graphs: list[tuple[SceneGraph, _Document, DataPath]] = [
            self._graph_of(i, t) for i, t in enumerate(self._file.tasks)
        ]
        self._tasks = self._checked_tasks()

    def tasks(self) -> tuple[GraphTask, ...]:
        return self._tasks

    def graph(self, key: str) -> dict[str, Any]:
        graph = self._graphs[int(key)][0]
        return {
            "nodes": [{"id": n.id, "class_name": n.class_name, "category": n.category,
                       "properties": list(n.properties), "states": list(n.states)} for n in graph.nodes],
            "edges": [{"from_id": e.from_id, "relation_type": e.relation_type, "to_id": e.to_id} for e in graph.edges],
        }

    def nodes(self, key: str) -> list[dict[str, Any]]:
        return self.graph(key)["nodes"]

    # -- checks ---------------------------------------------------------------------

    def _graph_of(self, index: int, entry: TaskEntry) -> tuple[SceneGraph, _Document, DataPath]:
        if entry.graph is not None:
            return entry.graph, self._document, ("tasks", index, "graph")
        target = (self.path.parent / (entry.graph_file or "")).resolve()
        try:
            document = _Document(target)
        except TaskFileError as exc:
            raise TaskFileError(f"graph_file {entry.graph_file!r}: {exc.problem}",
                                location=self._document.location(("tasks", index, "graph_file"))) from None
        if isinstance(document.data, dict) and "nodes" not in document.data and "init_graph" in document.data:
            document.data = document.data["init_graph"]  # eai-eval's init/final graph files
            prefix: DataPath = ("init_graph",)
        else:
            prefix = ()
        document.check_graph_size(document.data, prefix)
        try:
            graph = SceneGraph.model_validate(document.data)
        except ValidationError as exc:
            first = exc.errors(include_url=False)[0]
            where = prefix + tuple(first["loc"])
            raise TaskFileError(f"{first['msg']} (in the graph)", location=document.location(where)) from None
        return graph, document, prefix

    def _checked_tasks(self) -> tuple[GraphTask, ...]:
        from lera_flow.action_schemas.parser import parse_plan
        from lera_flow.envs.virtualhome.schema import action_schema

        schema = action_schema()
        names = _simulator_names()
        seen: dict[int, int] = {}
        out: list[GraphTask] = []
        for index, entry in enumerate(self._file.tasks):
            at: DataPath = ("tasks", index)
            task_id = entry.id if entry.id is not None else index + 1
            if task_id in seen:
                self._fail(at + ("id",), f"task id {task_id} is used twice (also by task {seen[task_id] + 1} of the file)")
            seen[task_id] = index
            graph, document, prefix = self._graphs[index]
            problem = _graph_problem(graph, names)
            if problem is not None:
                where, message = problem
                raise TaskFileError(message, location=document.location(prefix + where))
            self._check_goals(entry, graph, names, at)
            vocabulary = name_table(graph_names((n.class_name, n.id) for n in graph.nodes))
            try:
                parse_plan(entry.plan_text, schema, vocabulary)
            except PlanError as exc:
                where = at + ("plan",)
                if isinstance(entry.plan, list) and exc.step is not None and exc.step < len(entry.plan):
                    where += (exc.step,)  # one line per step: point at the line
                self._fail(where, f"the plan does not parse: {exc}")
            out.append(GraphTask(task_id=task_id, family=entry.family, instruction=entry.instruction,
                                 plan=entry.plan_text, goals=tuple(entry.goals), graph=str(index),
                                 info={"task_file": self.label, "variant": "original", "change_kind": None,
                                       "expected_failure_step": None}))
        return tuple(out)

    def _check_goals(self, entry: TaskEntry, graph: SceneGraph, names: dict[str, set[str]], at: DataPath) -> None:
        ids = {n.id for n in graph.nodes}
        for k, goal in enumerate(entry.goals):
            where = at + ("goals", k)
            missing = [i for i in goal.node_ids() if i not in ids]
            if missing:
                self._fail(where, f"goal names node {missing[0]}, which is not in the task's graph")
            if goal.state is not None:
                self._known(goal.state, names["State"], "state", where + ("state",))
            if goal.relation_type is not None:
                self._known(goal.relation_type, names["Relation"], "relation", where + ("relation_type",))
            for action in goal.actions:
                self._known(action.upper(), names["Action"], "action", where + ("action",))

    def _known(self, value: str, allowed: set[str], what: str, where: DataPath) -> None:
        if value not in allowed:
            raise TaskFileError(f"unknown {what} {value!r}", location=self._document.location(where),
                                suggestion=closest(value, allowed))

    def _fail(self, where: DataPath, message: str) -> None:
        raise TaskFileError(message, location=self._document.location(where))


def _simulator_names() -> dict[str, set[str]]:
    """The simulator's names for relations, states, properties and actions."""
    from lera_flow.envs.virtualhome.simulator import simulator

    sim = simulator()
    return {
        "Relation": set(sim.environment.Relation.__members__),
        "State": set(sim.environment.State.__members__),
        "Property": set(sim.environment.Property.__members__),
        "Action": set(sim.scripts.Action.__members__),
    }


EXCLUSIVE_STATES = {"OPEN": "CLOSED", "CLOSED": "OPEN", "ON": "OFF", "OFF": "ON", "CLEAN": "DIRTY",
                    "DIRTY": "CLEAN", "PLUGGED_IN": "PLUGGED_OUT", "PLUGGED_OUT": "PLUGGED_IN"}
"""States a node cannot hold together."""


def _graph_problem(graph: SceneGraph, names: dict[str, set[str]]) -> tuple[DataPath, str] | None:
    """The first problem of a graph: a repeated id, an unknown name, contradictory states, an
    edge to nowhere, no character."""
    ids: set[int] = set()
    for i, node in enumerate(graph.nodes):
        if node.id in ids:
            return ("nodes", i, "id"), f"node id {node.id} is used twice"
        ids.add(node.id)
        for field, allowed in (("properties", names["Property"]), ("states", names["State"])):
            for k, value in enumerate(getattr(node, field)):
                if value.upper() not in allowed:
                    hint = closest(value.upper(), allowed)
                    return ("nodes", i, field, k), f"unknown {field[:-1] if field == 'states' else 'property'} {value!r}" + (
                        f"; did you mean {hint!r}?" if hint else "")
        held: set[str] = set()
        for k, state in enumerate(s.upper() for s in node.states):
            held.add(state)
            if EXCLUSIVE_STATES.get(state) in held:
                return ("nodes", i, "states", k), (f"node {node.id} ({node.class_name}) is both "
                                                   f"{EXCLUSIVE_STATES[state]} and {state}; keep one")
    for i, edge in enumerate(graph.edges):
        if edge.relation_type.upper() not in names["Relation"]:
            hint = closest(edge.relation_type.upper(), names["Relation"])
            return ("edges", i, "relation_type"), f"unknown relation {edge.relation_type!r}" + (
                f"; did you mean {hint!r}?" if hint else "")
        for end in ("from_id", "to_id"):
            if getattr(edge, end) not in ids:
                return ("edges", i, end), f"edge {end} {getattr(edge, end)} is not a node of the graph"
    if not any(n.class_name == "character" for n in graph.nodes):
        return ("nodes",), "the graph has no character node (class_name: character)"
    return None
